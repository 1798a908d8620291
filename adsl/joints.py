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

import math
from typing import Any

import numpy as np

from adsl.asset import Asset, _children, ensure_asset
from adsl.axes import as_matrix4, as_vec3, finite, parse_axis, rotation3, suggest
from adsl.errors import DslArgumentError, DslLookupError, DslTypeError

__all__ = ["Joint", "JOINT_TYPES", "normalize_limit", "as_origin"]

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")
_SLACK = 1e-9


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
        raise DslArgumentError(
            f"{func}: origin must be None, a point (x, y, z) or a 4x4 matrix, got {origin!r:.80}"
        )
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


_SPEC_FIELDS = ("name", "joint_type", "axis", "origin", "limit", "initial", "effort", "velocity")


class Joint:
    """A joint spec: type, unit ``axis`` and ``origin`` (4x4) in the parent's
    zero-pose coordinates, ``limit`` (radians or scene units, ``None`` when
    unlimited), ``initial`` value, optional ``effort`` and ``velocity``.
    ``child``/``parent`` are set once attached."""

    def __init__(self, name: str, joint_type: str = "revolute", axis: Any = (0, 0, 1),
                 origin: Any = None, limit: Any = None, initial: float = 0.0,
                 effort: float | None = None, velocity: float | None = None) -> None:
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
        self.axis.setflags(write=False)  # shared with cached Scenes: never edit in place
        self.origin.setflags(write=False)
        self.child: Asset | None = None
        self.parent: Asset | None = None

    def __setattr__(self, key: str, value: Any) -> None:
        """Editing a field of an attached joint re-validates the whole spec and
        drops the cached geometry of the assets above it, so the next
        evaluation sees the change (cached Scenes share the old arrays)."""
        if key not in _SPEC_FIELDS or "velocity" not in self.__dict__:  # not a spec field, or in __init__
            object.__setattr__(self, key, value)
            return
        if key == "name":
            raise DslArgumentError(
                f"joint {self.name!r}: name cannot be changed after creation; attach the child again "
                f"under the new name (e.g. asset.revolute(child, ..., joint_name=...))"
            )
        spec = {field: self.__dict__[field] for field in _SPEC_FIELDS if field != "name"}
        if key == "joint_type" and value == "continuous":
            spec["limit"] = None
        spec[key] = value
        checked = Joint(self.name, **spec)
        self.__dict__.update({field: checked.__dict__[field] for field in _SPEC_FIELDS})
        if self.parent is not None:
            self.parent._touch()

    @property
    def is_continuous(self) -> bool:
        return self.joint_type == "revolute" and self.limit is None

    @property
    def axis_local(self) -> np.ndarray:
        """The axis in the joint frame (``R_originᵀ · axis``)."""
        return self.origin[:3, :3].T @ self.axis

    def motion_matrix(self, q: float) -> np.ndarray:
        """4x4 move of the child (in the parent's coordinates) at value ``q``."""
        m = np.eye(4)
        if self.joint_type == "revolute" and q != 0.0:
            pivot = self.origin[:3, 3]
            r = rotation3(self.axis, math.degrees(q))
            m[:3, :3] = r
            m[:3, 3] = pivot - r @ pivot
        elif self.joint_type == "prismatic":
            m[:3, 3] = self.axis * q
        return m

    def rebuilt(self, child: Asset, parent: Asset, matrix: np.ndarray | None) -> Joint:
        """A copy bound to ``child``/``parent``, with its frame mapped by ``matrix``."""
        new = object.__new__(Joint)
        new.__dict__.update(self.__dict__)
        new.child, new.parent = child, parent
        if matrix is not None:  # straight into __dict__: a derived copy, not an edit to validate
            origin = _rigid(matrix @ self.origin)
            axis = matrix[:3, :3] @ self.axis
            n = np.linalg.norm(axis)
            axis = axis / n if n > 1e-12 else self.axis.copy()
            axis.setflags(write=False)
            origin.setflags(write=False)
            new.__dict__.update(origin=origin, axis=axis)
        return new

    def to_dict(self) -> dict:
        return {
            "name": self.name, "joint_type": self.joint_type, "axis": self.axis.tolist(),
            "origin": self.origin.tolist(), "limit": self.limit, "initial": self.initial,
            "effort": self.effort, "velocity": self.velocity,
        }  # fmt: skip

    def __repr__(self) -> str:
        return (f"Joint({self.name!r}, {self.joint_type!r}, axis={np.round(self.axis, 6).tolist()}, "
                f"limit={self.limit}, initial={self.initial:g})")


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


def attach_joint(parent: Asset, joint_name: str, child_link: Any, *, joint_type: str = "revolute",
                 axis: Any = (0, 0, 1), origin: Any = None, limit: Any = None, initial: float = 0.0,
                 effort: float | None = None, velocity: float | None = None) -> Asset:
    """Attach ``child_link`` through a new joint; ``axis`` in the parent frame."""
    func = "attach_joint"
    if isinstance(child_link, str):
        raise DslTypeError(
            f"{func}: child_link must be the Asset to attach (attach_joint attaches it itself), got the name "
            f"{child_link!r}; to put a joint on a part that is already attached, call "
            f"asset.revolute({child_link!r}, ...) (limit=None makes it continuous), .prismatic or .fixed"
        )
    replacing = joint_name if isinstance(joint_name, str) and joint_name in parent._joints else None
    # The attached part of that very name may become the joint's link, as revolute() allows.
    own_part = isinstance(joint_name, str) and parent._parts.get(joint_name) is child_link
    parent._check_new_child_name(joint_name, func, allow=joint_name if own_part else replacing)
    if parent._boolean is not None:
        raise DslArgumentError(f"{func}: {parent.label!r} is a boolean result; joints go on a container")
    joint = Joint(joint_name, joint_type, axis, origin, limit, initial, effort, velocity)
    child = ensure_asset(child_link, func, "child_link", default_label=joint_name)
    part_name = next((n for n, c in parent._parts.items() if c is child), None)
    if part_name is not None:  # one of our own parts becomes the link: move it, do not copy
        del parent._parts[part_name]
        child._parent = None
    if replacing is not None:  # re-specifying an existing joint may keep its child
        parent._joints.pop(replacing).child._parent = None
    child = parent._adopt(child)
    joint.child, joint.parent = child, parent
    parent._joints[joint_name] = joint
    parent._touch()
    return child


def ergonomic_joint(parent: Asset, joint_type: str, child: Any, *, axis: Any, limit: Any,
                    origin: Any, initial: float, joint_name: str | None = None,
                    effort: float | None = None, velocity: float | None = None,
                    towards: Any = None) -> Asset:
    """``revolute``/``prismatic``/``fixed``: ``child`` is a part name or an Asset,
    ``axis`` is in the joint frame."""
    func = f"Asset.{joint_type}"
    frame = as_origin(origin, func)
    local_axis = parse_axis(axis, "axis", func)
    parent_axis = frame[:3, :3] @ local_axis
    if isinstance(child, str):
        name = child
        if name in parent._parts:
            link = parent._parts[name]
        elif name in parent._joints:
            link = parent._joints[name].child
        else:
            names = list(_children(parent))
            raise DslLookupError(
                f"{func}: {parent.label!r} has no part {name!r} to joint; parts are {names}"
                f"{suggest(name, names)} (attach it first or pass the Asset with joint_name=)"
            )
        joint_name = name if joint_name is None else joint_name
    else:
        link = ensure_asset(child, func, "child")
        if joint_name is None:
            raise DslTypeError(f"{func}: joint_name= is required when child is an Asset")
        name = next((n for n, c in parent._parts.items() if c is link), None)
        if name is None:
            name = next((n for n, j in parent._joints.items() if j.child is link), None)
    if towards is not None:
        parent_axis = _toward(parent, parent_axis, frame, towards, link, func)
    # Validate everything before touching the tree, so a bad call changes nothing.
    Joint(joint_name, joint_type, parent_axis, frame, limit, initial, effort, velocity)
    if name is not None and name in parent._parts:
        if joint_name != name:
            parent._check_new_child_name(joint_name, func)
        del parent._parts[name]
        link._parent = None
        if parent.__dict__.get(name) is link and name != joint_name:
            del parent.__dict__[name]
    elif name is not None and name != joint_name:  # renaming an existing joint child
        parent._check_new_child_name(joint_name, func)
        parent._joints.pop(name)
        link._parent = None
    return attach_joint(parent, joint_name, link, joint_type=joint_type, axis=parent_axis,
                        origin=frame, limit=limit, initial=initial, effort=effort,
                        velocity=velocity)


def _toward(parent: Asset, axis: np.ndarray, frame: np.ndarray, towards: Any, link: Asset,
            func: str) -> np.ndarray:
    """Flip ``axis`` so that it points from the joint origin toward ``towards``."""
    from adsl.bounds import shape_center

    if isinstance(towards, str):
        key = towards.strip()
        if key.lower() in ("origin", "parent", "parent_origin"):
            target = np.zeros(3)
        elif key in parent._parts and parent._parts[key] is not link:
            target = shape_center(parent._parts[key])
        elif key in parent._joints and parent._joints[key].child is not link:
            target = shape_center(parent._joints[key].child)
        else:
            names = [n for n, c in _children(parent).items() if c is not link]
            raise DslLookupError(
                f"{func}: towards={towards!r} names no sibling; use 'origin', a sibling name "
                f"{names}, an Asset or a point{suggest(key, names)}"
            )
    elif isinstance(towards, Asset):
        target = shape_center(towards)
    else:
        target = as_vec3(towards, "towards", func)
    return -axis if float(axis @ (target - frame[:3, 3])) < 0 else axis
