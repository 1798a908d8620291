"""Joints: revolute, continuous, prismatic and fixed links.

A joint's child is stored in the **same zero-pose coordinates** as its parent
(it is never rebased), and the joint keeps its ``origin`` frame and unit
``axis`` in those coordinates. Link frames are derived at evaluation, so
nested joints give the same geometry whichever is created first.

Kinematics: at value ``q`` the child moves by ``O · motion(q) · O⁻¹`` where
``O`` is the origin and ``motion`` a right-handed rotation by ``q`` radians
(revolute) or a translation by ``q`` scene units (prismatic) along the axis.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from adsl.axes import as_matrix4, as_vec3, finite, joint_motion, parse_axis, suggest
from adsl.choices import JOINT_TYPES, LIMIT_SLACK
from adsl.errors import DslArgumentError, DslTypeError

if TYPE_CHECKING:
    from adsl.asset import Asset

__all__ = ["Joint", "JOINT_TYPES", "normalize_limit", "as_origin"]

_SLACK = LIMIT_SLACK


def as_origin(origin: Any, func: str) -> np.ndarray:
    """``None`` (identity), a point (translation) or a rigid 4x4 as a new 4x4."""
    if origin is None:
        return np.eye(4)
    arr = np.asarray(origin, dtype=object)
    if arr.size == 3:
        m = np.eye(4)
        m[:3, 3] = as_vec3(origin, "origin", func)
        return m
    if arr.size != 16:
        raise DslArgumentError(f"{func}: origin must be None, a point (x, y, z) or a 4x4 matrix, got {origin!r:.80}")
    m = as_matrix4(origin, "origin", func)
    r = m[:3, :3]
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise DslArgumentError(
            f"{func}: origin must be a rigid frame (a rotation and a translation); its 3x3 part "
            f"is not a rotation: {np.round(r, 4).tolist()}"
        )
    return m


def normalize_limit(joint_type: str, limit: Any, func: str) -> tuple[float, float] | None:
    """Validated ``(lower, upper)`` or ``None`` (continuous revolute / fixed)."""
    if joint_type == "fixed":
        return None
    if limit is None:
        if joint_type == "prismatic":
            raise DslArgumentError(
                f"{func}: a prismatic joint needs a finite limit (lower, upper) in scene units, got None"
            )
        return None
    try:
        lo, hi = (float(limit[0]), float(limit[1]))
        if len(limit) != 2:
            raise TypeError
    except (TypeError, ValueError, IndexError):
        raise DslTypeError(f"{func}: limit must be (lower, upper) or None, got {limit!r}") from None
    if math.isnan(lo) or math.isnan(hi):
        raise DslArgumentError(f"{func}: limit must not contain NaN, got {limit!r}")
    if joint_type in ("revolute", "continuous") and lo == -math.inf and hi == math.inf:
        return None
    if math.isinf(lo) or math.isinf(hi):
        hint = " (use limit=None for a freely rotating joint)" if joint_type == "revolute" else ""
        raise DslArgumentError(f"{func}: limit bounds must both be finite, got {limit!r}{hint}")
    if lo > hi:
        raise DslArgumentError(f"{func}: limit lower {lo:g} is above upper {hi:g}; give (lower, upper)")
    return lo, hi


def _optional_rate(value: Any, name: str, func: str) -> float | None:
    if value is None:
        return None
    out = finite(value, name, func)
    if out < 0:
        raise DslArgumentError(f"{func}: {name} must be >= 0 or None, got {value!r}")
    return out


_SPEC_FIELDS = ("name", "joint_type", "axis", "origin", "limit", "initial", "effort", "velocity", "damping", "friction")


class Joint:
    """A joint spec: type, unit ``axis`` and ``origin`` (4x4) in the parent's
    zero-pose coordinates, ``limit`` (radians or scene units, ``None`` when
    unlimited), ``initial`` value, optional ``effort`` and ``velocity``.
    ``child``/``parent`` are set once attached. ``damping`` (N*s/m or
    N*m*s/rad) and ``friction`` (N or N*m, dry friction) are the joint's own
    losses in a simulator; ``None`` leaves them to the exporter's defaults
    (:mod:`adsl.export.dynamics`)."""

    def __init__(
        self,
        name: str,
        joint_type: str = "revolute",
        axis: Any = (0, 0, 1),
        origin: Any = None,
        limit: Any = None,
        initial: float = 0.0,
        effort: float | None = None,
        velocity: float | None = None,
        damping: float | None = None,
        friction: float | None = None,
    ) -> None:
        func = f"joint {name!r}"
        if not isinstance(joint_type, str) or joint_type.strip().lower() not in JOINT_TYPES:
            raise DslArgumentError(
                f"{func}: joint_type must be one of {', '.join(JOINT_TYPES)}, got {joint_type!r}"
                f"{suggest(joint_type, JOINT_TYPES)}"
            )
        joint_type = joint_type.strip().lower()
        if joint_type == "continuous":
            if limit is not None:
                raise DslArgumentError(f"{func}: a continuous joint takes no limit, got {limit!r}")
            joint_type = "revolute"
        self.name = name
        self.joint_type = joint_type
        self.axis = parse_axis(axis, "axis", func)
        self.origin = as_origin(origin, func)
        self.limit = normalize_limit(joint_type, limit, func)
        self.initial = finite(initial, "initial", func)
        if joint_type == "fixed" and abs(self.initial) > _SLACK:
            raise DslArgumentError(f"{func}: a fixed joint has no motion; initial must be 0, got {initial!r}")
        if self.limit is not None and not (self.limit[0] - _SLACK <= self.initial <= self.limit[1] + _SLACK):
            raise DslArgumentError(
                f"{func}: initial {self.initial:g} is outside limit {self.limit}; choose a value "
                f"inside the limit (or widen the limit)"
            )
        self.effort = _optional_rate(effort, "effort", func)
        self.velocity = _optional_rate(velocity, "velocity", func)
        self.damping = _optional_rate(damping, "damping", func)
        self.friction = _optional_rate(friction, "friction", func)
        self.axis.setflags(write=False)  # shared with cached Scenes: never edit in place
        self.origin.setflags(write=False)
        self.child: Asset | None = None
        self.parent: Asset | None = None
        self._on_edit: Callable[[], None] | None = None
        self._validated = True

    def __setattr__(self, key: str, value: Any) -> None:
        """Editing a field of an attached joint re-validates the whole spec and
        tells the tree it hangs in (``on_edit`` of :meth:`bound`), so the next
        evaluation sees the change (cached Scenes share the old arrays)."""
        if key not in _SPEC_FIELDS or not getattr(self, "_validated", False):  # not a spec field, or in __init__
            object.__setattr__(self, key, value)
            return
        if key == "name":
            raise DslArgumentError(
                f"joint {self.name!r}: name cannot be changed after creation; attach the child again "
                f"under the new name (e.g. asset.revolute(child, ..., joint_name=...))"
            )
        spec = {field: getattr(self, field) for field in _SPEC_FIELDS if field != "name"}
        if key == "joint_type" and value == "continuous":
            spec["limit"] = None
        spec[key] = value
        checked = Joint(self.name, **spec)
        for field in _SPEC_FIELDS:
            object.__setattr__(self, field, getattr(checked, field))
        if self._on_edit is not None:
            self._on_edit()

    @property
    def is_continuous(self) -> bool:
        return self.joint_type == "revolute" and self.limit is None

    @property
    def axis_local(self) -> np.ndarray:
        """The axis in the joint frame (``R_originᵀ · axis``)."""
        return self.origin[:3, :3].T @ self.axis

    def motion_matrix(self, q: float) -> np.ndarray:
        """4x4 move of the child (in the parent's coordinates) at value ``q``."""
        return joint_motion(self.joint_type, self.axis, q, pivot=self.origin[:3, 3])

    def transformed(self, matrix: np.ndarray) -> Joint:
        """An unbound copy with its frame mapped by ``matrix`` (made rigid again)."""
        origin = _rigid(matrix @ self.origin)
        axis = matrix[:3, :3] @ self.axis
        n = np.linalg.norm(axis)
        axis = axis / n if n > 1e-12 else self.axis.copy()
        axis.setflags(write=False)
        origin.setflags(write=False)
        new = copy.copy(self)  # a derived copy, not an edit to validate
        object.__setattr__(new, "origin", origin)
        object.__setattr__(new, "axis", axis)
        return new

    def bound(self, child: Asset, parent: Asset, on_edit: Callable[[], None]) -> Joint:
        """A copy attached between ``parent`` and ``child``; ``on_edit`` runs after each field edit."""
        new = copy.copy(self)
        for key, value in (("child", child), ("parent", parent), ("_on_edit", on_edit)):
            object.__setattr__(new, key, value)
        return new

    def to_dict(self) -> dict:
        return {
            "name": self.name, "joint_type": self.joint_type, "axis": self.axis.tolist(),
            "origin": self.origin.tolist(), "limit": self.limit, "initial": self.initial,
            "effort": self.effort, "velocity": self.velocity, "damping": self.damping, "friction": self.friction,
        }  # fmt: skip

    def __repr__(self) -> str:
        return (
            f"Joint({self.name!r}, {self.joint_type!r}, axis={np.round(self.axis, 6).tolist()}, "
            f"limit={self.limit}, initial={self.initial:g})"
        )


def _rigid(m: np.ndarray) -> np.ndarray:
    """The nearest rigid frame (scale and shear removed, translation kept)."""
    u, _, vt = np.linalg.svd(m[:3, :3])
    r = u @ vt
    if np.linalg.det(r) < 0:
        u[:, -1] *= -1
        r = u @ vt
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = r, m[:3, 3]
    return out
