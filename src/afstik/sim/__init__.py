"""Running a controller on a plant: the loop and what happens around the step.

* [`afstik.sim.simulator`][afstik.sim.simulator]: the fixed-step loop (``simulate``);
* [`afstik.sim.result`][afstik.sim.result]: the result object, with metrics, plots and export;
* [`afstik.sim.metrics`][afstik.sim.metrics]: IAE, ISE, ITAE and the other tracking metrics;
* [`afstik.sim.actuators`][afstik.sim.actuators]: actuator saturation and measurement delay;
* [`afstik.sim.limits`][afstik.sim.limits]: joint position and velocity limits;
* [`afstik.sim.uncertainty`][afstik.sim.uncertainty]: how the true arm and the model differ.

The package imports none of them itself (the plants import the result
module, and the loop imports the plants), so import the module you need.
"""
