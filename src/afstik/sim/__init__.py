"""Running a controller on a plant: the loop and what happens around the step.

* :mod:`afstik.sim.simulator`: the fixed-step loop (``simulate``);
* :mod:`afstik.sim.result`: the result object, with metrics, plots and export;
* :mod:`afstik.sim.metrics`: IAE, ISE, ITAE and the other tracking metrics;
* :mod:`afstik.sim.actuators`: actuator saturation and measurement delay;
* :mod:`afstik.sim.limits`: joint position and velocity limits;
* :mod:`afstik.sim.uncertainty`: how the true arm and the model differ.

The package imports none of them itself (the plants import the result
module, and the loop imports the plants), so import the module you need.
"""
