"""What one run is: its settings, parsed and checked once.

* :mod:`afstik.spec.defaults`: the one table of defaults every layer reads;
* :mod:`afstik.spec.run`: :class:`~afstik.spec.run.RunSpec`, one run in plain
  values (``afstik.Scenario`` is the same class), and its TOML form
  (``run.toml``);
* :mod:`afstik.spec.config`: experiment files (TOML or JSON) for
  ``afstik run --config FILE``: their keys and the checks of every value;
* :mod:`afstik.spec.build`: :func:`~afstik.spec.build.build_run`, from a spec
  to the controller, path, plant and initial state of the run;
* :mod:`afstik.spec.toml`: the TOML writer behind ``run.toml`` and
  supervisor files.
"""
