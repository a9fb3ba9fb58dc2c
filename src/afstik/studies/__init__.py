"""Studies made of many runs: the paper's experiments, batches, robustness.

* [`afstik.studies.experiments`][afstik.studies.experiments]: the paper's two experiments and
  ``afstik reproduce``;
* [`afstik.studies.batch`][afstik.studies.batch]: many runs in one call, compiled and parallel;
* [`afstik.studies.scenarios`][afstik.studies.scenarios]: the named robustness scenarios;
* [`afstik.studies.robustness`][afstik.studies.robustness]: every method over those scenarios.
"""
