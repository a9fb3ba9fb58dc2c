"""Numbers and vectors as users type them: ``0.9*pi``, ``-pi/2``, ``0,0.9*pi``.

Shared by the command line and the experiment-file loader. Only numbers,
``pi`` (or ``π``) and ``+ - * /`` are accepted; nothing is evaluated as Python.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable

import numpy as np

from afstik.errors import InputError

__all__ = ["parse_number", "parse_vector"]

_OPS: dict[type, Callable[..., float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}


def parse_number(field: str, text: str) -> float:
    """A finite number; accepts ``pi`` and + - * / (e.g. ``0.9*pi``, ``-pi/2``)."""

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        raise ValueError

    text = str(text).strip()
    try:
        value = ev(ast.parse(text.replace("π", "pi"), mode="eval"))
    except (SyntaxError, ValueError, ZeroDivisionError, OverflowError, RecursionError):
        raise InputError(field, text, "a finite number, optionally with pi, e.g. 0.9*pi") from None
    if not math.isfinite(value):
        raise InputError(field, text, "a finite number")
    return value


def parse_vector(field: str, text: str, length: int | None = None) -> np.ndarray:
    """Comma-separated numbers (see [`parse_number`][afstik.parsing.parse_number]), e.g.
    ``0,0.9*pi``."""
    parts = [p for p in str(text).split(",")]
    if any(not p.strip() for p in parts):
        raise InputError(field, text, "comma-separated finite numbers, e.g. 0,0.9*pi")
    vals = np.array([parse_number(field, p) for p in parts])
    if length is not None and vals.size != length:
        raise InputError(field, text, f"exactly {length} comma-separated numbers")
    return vals
