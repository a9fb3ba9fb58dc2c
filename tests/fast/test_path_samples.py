"""The compiled path sampling against numpy's evaluation, for every path with a kernel code."""

from __future__ import annotations

import numpy as np
import pytest

from afstik.fast.pack import path_code
from afstik.fast.path_samples import sample_path
from afstik.paths.planar import (
    Butterfly,
    ButterflyPrinted,
    Circle,
    FigureEight,
    Rose,
    WithOrientation,
)

CODED = [
    FigureEight(),
    FigureEight(ax=0.3, ay=1.2, wx=0.7, wy=0.2),
    Circle(),
    Circle(cx=0.2, cy=-0.4, radius=0.3, omega=1.3, phase=0.7),
    Butterfly(),
    Butterfly(sx=0.2, sy=0.1, cx=0.5, cy=-0.5),
    Rose(),
    Rose(petals=3, omega=0.9, phase=-0.4),
    WithOrientation(FigureEight(), 0.3),
    WithOrientation(Circle(), -1.1),
    WithOrientation(Butterfly(), 0.0),
    WithOrientation(Rose(petals=5), 0.5),
]


@pytest.mark.parametrize("traj", CODED, ids=lambda p: repr(p)[:40])
def test_equal_to_numpy(traj):
    t = np.arange(40_001) * 2e-3
    got = sample_path(traj, t)
    assert got is not None
    for a, b in zip(got, traj.evaluate(t), strict=True):
        assert a.shape == b.shape and a.flags.c_contiguous
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_every_code_is_covered():
    assert {path_code(p)[0] for p in CODED} == {0, 1, 2, 3}


def test_a_path_without_a_code():
    assert sample_path(ButterflyPrinted(), np.arange(10) * 1e-3) is None
