"""Affine transforms: matrix constructors and transformed copies of shapes.

Rotation angles are **degrees** and follow the right-hand rule: +90 about +x
maps +y to +z, about +y maps +z to +x, about +z maps +x to +y. Every
``*_shape`` function returns a new tree and never moves its input.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from adsl.asset import Asset, ensure_asset, rebuild, translated
from adsl.axes import T, as_matrix4, as_vec3, finite, is_number, parse_axis, rotation3
from adsl.errors import DslArgumentError, DslTypeError

__all__ = [
    "translation_matrix", "scaling_matrix", "rotation_matrix", "euler_matrix",
    "transform_shape", "translate_shape", "scale_shape", "rotate_shape",
]  # fmt: skip


def _about(m3: np.ndarray, center: np.ndarray) -> T:
    out = np.eye(4)
    out[:3, :3] = m3
    out[:3, 3] = center - m3 @ center
    return out.view(T)


def translation_matrix(offset: Any) -> T:
    """4x4 translation by ``offset`` (3 numbers)."""
    out = np.eye(4)
    out[:3, 3] = as_vec3(offset, "offset", "translation_matrix")
    return out.view(T)


def _scale3(scale: Any, func: str) -> np.ndarray:
    if is_number(scale):
        s = np.full(3, finite(scale, "scale", func))
    else:
        s = as_vec3(scale, "scale", func)
    if np.any(np.abs(s) < 1e-12):
        raise DslArgumentError(
            f"{func}: scale factors must be non-zero (a zero factor flattens the solid), got {tuple(s.tolist())}"
        )
    return s


def scaling_matrix(scale: Any = None, center: Any = (0, 0, 0), *, s: Any = None) -> T:
    """4x4 scaling by ``scale`` (a number or 3 factors) about ``center``.
    Negative factors mirror. ``s=`` is accepted as an alias of ``scale``."""
    scale = _alias(scale, s, "scaling_matrix")
    c = np.zeros(3) if center is None else as_vec3(center, "center", "scaling_matrix")
    return _about(np.diag(_scale3(scale, "scaling_matrix")), c)


def _alias(scale: Any, s: Any, func: str) -> Any:
    if scale is not None and s is not None:
        raise DslTypeError(f"{func}: give scale= or s=, not both")
    if scale is None and s is None:
        raise DslTypeError(f"{func}: missing the scale factor (a number or 3 factors)")
    return scale if scale is not None else s


def rotation_matrix(axis: Any, angle: float, center: Any = (0, 0, 0)) -> T:
    """4x4 right-handed rotation by ``angle`` **degrees** about ``axis``
    (``'+x'`` ... ``'-z'`` or a vector) through ``center``."""
    u = parse_axis(axis, "axis", "rotation_matrix")
    a = finite(angle, "angle", "rotation_matrix")
    c = np.zeros(3) if center is None else as_vec3(center, "center", "rotation_matrix")
    return _about(rotation3(u, a), c)


def euler_matrix(euler: Any, center: Any = (0, 0, 0)) -> T:
    """Rotation by ``euler=(ax, ay, az)`` degrees about world x, then y, then z
    (``Rz @ Ry @ Rx``) through ``center``."""
    e = as_vec3(euler, "euler", "rotate_shape")
    r = (
        rotation3(np.array([0, 0, 1.0]), e[2])
        @ rotation3(np.array([0, 1.0, 0]), e[1])
        @ rotation3(np.array([1.0, 0, 0]), e[0])
    )
    return _about(r, as_vec3(center, "center", "rotate_shape"))


def transform_shape(shape: Asset, matrix: Any) -> Asset:
    """A copy of ``shape`` with ``matrix`` (4x4 affine, invertible) applied to
    every solid, joint origin and axis."""
    shape = ensure_asset(shape, "transform_shape")
    m = as_matrix4(matrix, "matrix", "transform_shape")
    if abs(np.linalg.det(m[:3, :3])) < 1e-15:
        raise DslArgumentError("transform_shape: matrix is singular (it would flatten the solids)")
    return rebuild(shape, m)


def translate_shape(shape: Asset, offset: Any) -> Asset:
    """A copy of ``shape`` moved by ``offset``."""
    shape = ensure_asset(shape, "translate_shape")
    return translated(shape, as_vec3(offset, "offset", "translate_shape"))


def _center_of(shape: Asset, center: Any, func: str) -> np.ndarray:
    if center is None:
        from adsl.bounds import shape_center

        return shape_center(shape)
    return as_vec3(center, "center", func)


def scale_shape(shape: Asset, scale: Any = None, center: Any = None, *, s: Any = None) -> Asset:
    """A copy of ``shape`` scaled by ``scale`` about ``center`` (default: the
    centre of its exact box). ``s=`` is accepted as an alias of ``scale``."""
    shape = ensure_asset(shape, "scale_shape")
    factors = _scale3(_alias(scale, s, "scale_shape"), "scale_shape")
    c = _center_of(shape, center, "scale_shape")
    return rebuild(shape, _about(np.diag(factors), c))


def rotate_shape(
    shape: Asset, axis: Any = None, angle: float | None = None, center: Any = None, *, euler: Any = None
) -> Asset:
    """A copy of ``shape`` rotated by ``angle`` degrees about ``axis``, or by
    ``euler=(ax, ay, az)`` degrees (x first, then y, then z), about ``center``
    (default: the centre of its exact box)."""
    shape = ensure_asset(shape, "rotate_shape")
    if euler is not None:
        if axis is not None or angle is not None:
            raise DslTypeError("rotate_shape: give either axis= and angle= or euler=, not both")
        c = _center_of(shape, center, "rotate_shape")
        return rebuild(shape, euler_matrix(euler, c))
    if axis is None or angle is None:
        raise DslTypeError(
            f"rotate_shape: needs axis= and angle= (degrees), or euler=(ax, ay, az); got axis={axis!r}, angle={angle!r}"
        )
    u = parse_axis(axis, "axis", "rotate_shape")
    a = finite(angle, "angle", "rotate_shape")
    c = _center_of(shape, center, "rotate_shape")
    return rebuild(shape, _about(rotation3(u, a), c))
