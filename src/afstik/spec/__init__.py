"""What one run is: its settings, parsed and checked once.

* [`afstik.spec.defaults`][afstik.spec.defaults]: the one table of defaults every layer reads;
* [`afstik.spec.run`][afstik.spec.run]: [`RunSpec`][afstik.spec.run.RunSpec], one run in plain
  values (``afstik.Scenario`` is the same class), and its TOML form
  (``run.toml``);
* [`afstik.spec.config`][afstik.spec.config]: experiment files (TOML or JSON) for
  ``afstik run --config FILE``: their keys and the checks of every value;
* [`afstik.spec.build`][afstik.spec.build]: [`build_run`][afstik.spec.build.build_run], from a spec
  to the controller, path, plant and initial state of the run;
* [`afstik.spec.toml`][afstik.spec.toml]: the TOML writer behind ``run.toml`` and
  supervisor files.
"""
