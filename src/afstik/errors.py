"""Errors raised for bad input and infeasible requests.

Every user-facing error names the field, the value that was given and what is
allowed, on one line, so that the CLI can print it as is and exit with code 2.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = [
    "AfstikError",
    "InputError",
    "FileError",
    "UnreachablePathError",
    "check_finite",
    "check_positive",
    "check_choice",
    "check_vector",
]


class AfstikError(Exception):
    """Base class of every error afstik raises on purpose."""


class InputError(AfstikError, ValueError):
    """A value given by the user is not allowed.

    Parameters
    ----------
    field : str
        Name of the parameter, flag or configuration key.
    value : object
        The offending value, as given.
    allowed : str
        Human-readable description of what is allowed.
    """

    def __init__(self, field: str, value: object, allowed: str):
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field}: got {_short(value)}; allowed: {allowed}")


class FileError(InputError):
    """A file cannot be read or parsed: an [`InputError`][afstik.errors.InputError] whose
    message is the one line given (naming the file, and the line where known)."""

    def __init__(self, message: str):
        self.field, self.value, self.allowed = message, None, ""
        AfstikError.__init__(self, message)


class UnreachablePathError(AfstikError, ValueError):
    """The desired path leaves the robot's workspace.

    Carries the first sample time ``t`` (s) and point ``point`` (task units)
    that cannot be reached.
    """

    def __init__(self, trajectory: str, t: float, point: np.ndarray, reason: str):
        self.trajectory = trajectory
        self.t = float(t)
        self.point = np.asarray(point, dtype=float)
        coords = ", ".join(f"{v:.4g}" for v in self.point)
        super().__init__(
            f"trajectory {trajectory!r} leaves the workspace: first point outside at "
            f"t = {self.t:.4g} s, x_d = ({coords}); {reason}"
        )


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_finite(field: str, value: float) -> float:
    """Return ``value`` as a float, or raise [`InputError`][afstik.errors.InputError] if not
    finite."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "a finite real number") from None
    if not math.isfinite(v):
        raise InputError(field, value, "a finite real number")
    return v


def check_positive(field: str, value: float) -> float:
    """Return ``value`` as a float, or raise [`InputError`][afstik.errors.InputError] unless finite
    and > 0."""
    v = check_finite(field, value)
    if v <= 0.0:
        raise InputError(field, value, "a finite number > 0")
    return v


def check_choice(field: str, value: str, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise
    [`InputError`][afstik.errors.InputError]."""
    choices = list(choices)
    if value not in choices:
        raise InputError(field, value, "one of " + ", ".join(choices))
    return value


def check_vector(field: str, value, length: int | None = None) -> np.ndarray:
    """Return ``value`` as a finite 1-D float array, optionally of a given length."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, value, "a list of finite real numbers") from None
    if arr.ndim != 1:
        raise InputError(field, value, "a 1-D list of finite real numbers")
    if length is not None and arr.shape[0] != length:
        raise InputError(field, value, f"exactly {length} finite real numbers")
    if not np.all(np.isfinite(arr)):
        raise InputError(field, value, "finite real numbers only")
    return arr
