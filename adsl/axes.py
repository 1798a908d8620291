"""Vectors, axis names and argument validation shared by every DSL module.

World convention: ``+x`` right, ``+y`` inward (away from the viewer), ``+z`` up.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from numbers import Real
from typing import Any

import numpy as np

from adsl.choices import AXIS_NAMES
from adsl.errors import DslArgumentError, DslTypeError

__all__ = [
    "P",
    "T",
    "as_vec3",
    "parse_axis",
    "signed_axis",
    "unsigned_axis_name",
    "axis_index",
    "AXIS_NAMES",
]

_DIRECTION_WORDS = {"up": "+z", "down": "-z", "right": "+x", "left": "-x", "back": "+y", "front": "-y"}
_AXIS_VECTORS = {
    "x": (0, 1.0), "+x": (0, 1.0), "-x": (0, -1.0),
    "y": (1, 1.0), "+y": (1, 1.0), "-y": (1, -1.0),
    "z": (2, 1.0), "+z": (2, 1.0), "-z": (2, -1.0),
}  # fmt: skip


class P(np.ndarray):
    """A 3D point or vector: ``P(1, 2, 3)`` or ``P((1, 2, 3))`` (a float ndarray).

    Also used as a type hint; every function taking a ``P`` accepts any
    sequence of three numbers.
    """

    def __new__(cls, *values: Any) -> P:
        data = values[0] if len(values) == 1 else values
        return as_vec3(data, "P").view(cls)


class T(np.ndarray):
    """A 4x4 affine transform (a float ndarray); ``T()`` is the identity."""

    def __new__(cls, matrix: Any = None) -> T:
        if matrix is None:
            return np.eye(4).view(cls)
        return as_matrix4(matrix, "T").view(cls)


def suggest(value: Any, choices: Sequence[str]) -> str:
    """A ' (did you mean ...?)' hint for a misspelt choice, or ''."""
    if not isinstance(value, str):
        return ""
    close = difflib.get_close_matches(value.strip().lower(), list(choices), n=2, cutoff=0.5)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


def _where(func: str | None, name: str) -> str:
    return f"{func}: {name}" if func else name


def is_number(value: Any) -> bool:
    return isinstance(value, (Real, np.number)) and not isinstance(value, (bool, np.bool_))


def finite(value: Any, name: str, func: str | None = None) -> float:
    """``value`` as a finite float, else a clear error."""
    if not is_number(value):
        raise DslTypeError(f"{_where(func, name)} must be a number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise DslArgumentError(f"{_where(func, name)} must be finite, got {value!r}")
    return out


def positive(value: Any, name: str, func: str | None = None) -> float:
    """``value`` as a finite float > 0."""
    out = finite(value, name, func)
    if out <= 0:
        raise DslArgumentError(f"{_where(func, name)} must be > 0, got {value!r}")
    return out


def non_negative(value: Any, name: str, func: str | None = None) -> float:
    """``value`` as a finite float >= 0."""
    out = finite(value, name, func)
    if out < 0:
        raise DslArgumentError(f"{_where(func, name)} must be >= 0, got {value!r}")
    return out


def as_vec3(value: Any, name: str = "value", func: str | None = None) -> np.ndarray:
    """Three finite floats as a new ``(3,)`` array; raises naming ``name`` otherwise."""
    if isinstance(value, str) or value is None:
        raise DslTypeError(f"{_where(func, name)} must be 3 numbers, got {value!r}")
    try:
        arr = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise DslTypeError(f"{_where(func, name)} must be 3 numbers, got {value!r}") from None
    if arr.shape != (3,):
        raise DslArgumentError(f"{_where(func, name)} must be 3 numbers (x, y, z), got {value!r}")
    if not np.all(np.isfinite(arr)):
        raise DslArgumentError(f"{_where(func, name)} must be finite, got {value!r}")
    return arr


def as_matrix4(value: Any, name: str = "matrix", func: str | None = None) -> np.ndarray:
    """A finite affine 4x4 matrix (last row 0 0 0 1) as a new array."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise DslTypeError(f"{_where(func, name)} must be a 4x4 matrix, got {value!r}") from None
    if arr.size != 16:
        raise DslArgumentError(f"{_where(func, name)} must be a 4x4 matrix, got shape {arr.shape}")
    arr = arr.reshape(4, 4)
    if not np.all(np.isfinite(arr)):
        raise DslArgumentError(f"{_where(func, name)} must contain only finite numbers")
    if not np.allclose(arr[3], (0, 0, 0, 1), atol=1e-12):
        raise DslArgumentError(
            f"{_where(func, name)} must be affine (last row 0 0 0 1), got last row {arr[3].tolist()}"
        )
    return arr


def signed_axis(axis: Any, name: str = "axis", func: str | None = None) -> tuple[int, float]:
    """A cardinal axis (``'x'``, ``'+y'``, ``'-z'`` or a unit cardinal vector) as
    ``(index, sign)``."""
    if isinstance(axis, str):
        key = axis.strip().lower()
        if key in _AXIS_VECTORS:
            return _AXIS_VECTORS[key]
        raise DslArgumentError(
            f"{_where(func, name)} must be one of {', '.join(AXIS_NAMES)} "
            f"(or x, y, z), got {axis!r}{f' (did you mean {_DIRECTION_WORDS[key]!r}?)' if key in _DIRECTION_WORDS else suggest(axis, AXIS_NAMES)}"
        )
    vec = as_vec3(axis, name, func)
    nonzero = np.flatnonzero(np.abs(vec) > 1e-12)
    if len(nonzero) != 1:
        raise DslArgumentError(f"{_where(func, name)} must be a cardinal axis such as '+z' or (0, 0, 1), got {axis!r}")
    k = int(nonzero[0])
    return k, float(np.sign(vec[k]))


def parse_axis(axis: Any, name: str = "axis", func: str | None = None) -> np.ndarray:
    """A direction: a signed cardinal name (``'+x'``, ``'-z'``, ``'y'``) or any
    non-zero 3-vector, returned as a new **unit** vector."""
    if isinstance(axis, str):
        k, s = signed_axis(axis, name, func)
        out = np.zeros(3)
        out[k] = s
        return out
    vec = as_vec3(axis, name, func)
    norm = float(np.linalg.norm(vec))
    if norm < 1e-12:
        raise DslArgumentError(f"{_where(func, name)} must be a non-zero direction, got {axis!r}")
    return vec / norm


def unsigned_axis_name(axis: Any, name: str = "axis", func: str | None = None) -> str:
    """``'x'``, ``'y'`` or ``'z'`` for a cardinal axis given with or without sign."""
    return "xyz"[signed_axis(axis, name, func)[0]]


def axis_index(axis: Any, name: str = "axis", func: str | None = None) -> int:
    """0, 1 or 2 for a cardinal axis (sign ignored)."""
    return signed_axis(axis, name, func)[0]


def color3(value: Any, name: str = "color", func: str | None = None) -> tuple[float, float, float]:
    """An RGB colour of three floats in [0, 1]."""
    rgb = as_vec3(value, name, func)
    if np.any(rgb < 0) or np.any(rgb > 1):
        hint = " (divide 0-255 values by 255)" if np.any(rgb > 1) else ""
        raise DslArgumentError(f"{_where(func, name)} channels must be in [0, 1], got {tuple(rgb.tolist())}{hint}")
    return (float(rgb[0]), float(rgb[1]), float(rgb[2]))


def alpha01(value: Any, name: str = "alpha", func: str | None = None) -> float | None:
    """``None`` (opaque) or an opacity in [0, 1]."""
    if value is None:
        return None
    out = finite(value, name, func)
    if not 0.0 <= out <= 1.0:
        raise DslArgumentError(f"{_where(func, name)} must be in [0, 1] or None, got {value!r}")
    return out


def rotation3(axis: np.ndarray, degrees: float) -> np.ndarray:
    """Right-handed 3x3 rotation by ``degrees`` about the unit vector ``axis``."""
    x, y, z = axis
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def joint_motion(joint_type: str, axis: np.ndarray, q: float, pivot: np.ndarray | None = None) -> np.ndarray:
    """4x4 forward kinematics of one joint at value ``q``: a right-handed
    rotation by ``q`` radians about the unit ``axis`` through ``pivot``
    (revolute, continuous) or a move by ``q`` along it (prismatic); fixed
    joints do not move. The language's joints and the Scene's both use it."""
    m = np.eye(4)
    if joint_type in ("revolute", "continuous") and q != 0.0:
        r = rotation3(axis, math.degrees(float(q)))
        m[:3, :3] = r
        if pivot is not None:
            m[:3, 3] = pivot - r @ pivot
    elif joint_type == "prismatic":
        m[:3, 3] = axis * float(q)
    return m
