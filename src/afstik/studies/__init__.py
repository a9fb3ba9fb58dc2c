"""Studies made of many runs: the paper's experiments, batches, robustness.

* :mod:`afstik.studies.experiments`: the paper's two experiments and
  ``afstik reproduce``;
* :mod:`afstik.studies.batch`: many runs in one call, compiled and parallel;
* :mod:`afstik.studies.scenarios`: the named robustness scenarios;
* :mod:`afstik.studies.robustness`: every method over those scenarios.
"""
