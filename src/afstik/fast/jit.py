"""How afstik compiles its kernels: the flag sets, typed, and one decorator.

Every compiled function of `afstik.fast` is made by
[`compiled`][afstik.fast.jit.compiled] with one of three flag sets:

* ``JIT``: cached, releases the GIL, numpy's error model (``x / 0`` gives
  inf or nan as in the readable path instead of raising; it also lets LLVM
  optimise the loop, measured about 2x);
* ``INLINE``: ``JIT``, inlined at the Numba IR level (helpers that allocate,
  the set-up before a loop);
* ``STEP``: ``JIT``, compiled without reference counting (``_nrt=False``: the
  step helpers take arrays and scalars and allocate nothing) and inlined by
  LLVM (``forceinline``). Inlined at the Numba IR level instead, every
  helper's array arguments took a reference-count update on entry and exit
  that numba could not prune (26 per planar step); a plain call passing arrays
  costs about 0.4 us, more than the work (both measured).

Why a wrapper and not ``njit(**flags)``: numba's own type stubs list the
options ``njit`` takes, and ``_nrt`` is not among them, so a flag set that
holds it cannot be typed as numba's options. [`JitFlags`][afstik.fast.jit.JitFlags]
types every key afstik uses (a misspelt key or value is a type error), and
[`compiled`][afstik.fast.jit.compiled] hands them to numba in one place,
returning numba's typed ``Dispatcher`` of the function it compiles.

Examples
--------
>>> from afstik.fast.jit import JIT, compiled
>>> sorted(JIT)
['cache', 'error_model', 'nogil']
>>> @compiled({"nogil": True, "error_model": "numpy"})  # no cache: a doctest has no file
... def ratio(x, y):
...     return x / y
>>> ratio(3.0, 2.0)  # compiled at the first call (the function itself under NUMBA_DISABLE_JIT=1)
1.5
>>> compiled({"cahce": True})
Traceback (most recent call last):
    ...
TypeError: compiled: unknown numba option(s) ['cahce']
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal, TypedDict, TypeVar

from numba import njit

if TYPE_CHECKING:
    from numba.core.dispatcher import Dispatcher

F = TypeVar("F", bound=Callable[..., object])


class JitFlags(TypedDict, total=False):
    """The numba options afstik compiles with (all optional, numba's defaults otherwise)."""

    cache: bool
    nogil: bool
    parallel: bool
    error_model: Literal["python", "numpy"]
    fastmath: bool | set[str]
    inline: Literal["never", "always"]
    forceinline: bool
    # numba's internal switch for its reference-counting runtime (no allocation allowed)
    _nrt: bool


JIT: JitFlags = {"cache": True, "nogil": True, "error_model": "numpy"}
INLINE: JitFlags = {**JIT, "inline": "always"}
STEP: JitFlags = {**JIT, "_nrt": False, "forceinline": True}


def compiled(flags: JitFlags, **more: Any) -> Callable[[F], Dispatcher[F]]:
    """A decorator that compiles a function in nopython mode with ``flags``.

    Parameters
    ----------
    flags
        One of ``JIT``, ``INLINE``, ``STEP`` (or a set of your own).
    **more
        Options added to ``flags`` for this function alone (``fastmath=...``,
        ``parallel=True``); they take the keys of `JitFlags`.

    Returns
    -------
    Callable
        numba's ``njit`` decorator for those options. Under
        ``NUMBA_DISABLE_JIT=1`` it returns the function unchanged, as
        ``njit`` does.
    """
    options: dict[str, Any] = {**flags, **more}
    unknown = set(options) - set(JitFlags.__annotations__)
    if unknown:
        raise TypeError(f"compiled: unknown numba option(s) {sorted(unknown)}")
    decorator: Callable[[F], Dispatcher[F]] = njit(**options)
    return decorator
