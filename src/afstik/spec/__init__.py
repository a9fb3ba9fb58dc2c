"""What one run is: its settings, parsed and checked once.

* :mod:`afstik.spec.config`: experiment files (TOML or JSON) for
  ``afstik run --config FILE``.
"""
