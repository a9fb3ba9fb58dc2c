"""Shared test set-up: deterministic, untimed hypothesis and a seeded generator."""

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# The same examples on every run, no deadlines (CI machines are noisy).
settings.register_profile(
    "afstik",
    derandomize=True,
    deadline=None,
    database=None,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
settings.load_profile("afstik")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
