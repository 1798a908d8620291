"""Building joints on a tree: :meth:`Asset.revolute`, :meth:`Asset.prismatic`,
:meth:`Asset.fixed` and the low-level :meth:`Asset.attach_joint`.

The ergonomic forms take a part name or an Asset and an axis in the joint
frame; they validate the whole joint before touching the tree, so a bad call
changes nothing, and then hand it to ``attach_joint`` (axis in the parent
frame), which owns the one edit of the node's joint table.
:class:`adsl.asset.Asset` inherits these methods. Like :mod:`adsl.editing`,
this module never imports :mod:`adsl.asset` (that would be an import cycle):
it edits the tree through the node's internal API (``_adopt``, ``_release``,
``_check_new_child_name``, ``_touch``, ``_asset_argument``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from adsl.axes import as_vec3, parse_axis, suggest
from adsl.errors import DslArgumentError, DslLookupError, DslTypeError
from adsl.joints import Joint, as_origin
from adsl.walks import box_center, children_of

if TYPE_CHECKING:
    from adsl.asset import Asset

__all__ = ["JointBuilding"]


class JointBuilding:
    """The joint-building methods of :class:`adsl.asset.Asset`."""

    def revolute(
        self,
        child,
        *,
        axis=(0, 0, 1),
        limit=(-math.pi, math.pi),
        origin=(0, 0, 0),
        initial=0.0,
        joint_name=None,
        effort=None,
        velocity=None,
        damping=None,
        friction=None,
    ) -> Asset:
        """Joint ``child`` (a part name or an Asset) by a hinge; returns the child link.

        ``axis`` is in the joint frame (``origin``'s rotation applied); angles in
        radians; ``limit=None`` or ``(-inf, inf)`` makes it continuous.
        ``damping`` (N*m*s/rad) and ``friction`` (N*m) are the hinge's losses
        in a simulator (default: set by the exporter from what the joint carries).
        """
        return self._ergonomic_joint(
            "revolute",
            child,
            axis=axis,
            limit=limit,
            origin=origin,
            initial=initial,
            joint_name=joint_name,
            effort=effort,
            velocity=velocity,
            damping=damping,
            friction=friction,
        )

    def prismatic(
        self,
        child,
        *,
        axis=(0, 0, 1),
        limit=(0.0, 1.0),
        origin=None,
        initial=0.0,
        towards=None,
        joint_name=None,
        effort=None,
        velocity=None,
        damping=None,
        friction=None,
    ) -> Asset:
        """Joint ``child`` by a slider along ``axis`` (joint frame); returns the child link.

        ``towards`` (a sibling name, an Asset, a point or ``'origin'``) flips the
        axis so positive motion heads toward that target. ``damping`` (N*s/m)
        and ``friction`` (N) are the slide's losses in a simulator.
        """
        return self._ergonomic_joint(
            "prismatic",
            child,
            axis=axis,
            limit=limit,
            origin=origin,
            initial=initial,
            joint_name=joint_name,
            effort=effort,
            velocity=velocity,
            towards=towards,
            damping=damping,
            friction=friction,
        )

    def fixed(self, child, *, joint_name=None, origin=None) -> Asset:
        """Make ``child`` its own rigidly fixed link; returns the child link."""
        return self._ergonomic_joint(
            "fixed", child, axis=(0, 0, 1), limit=None, origin=origin, initial=0.0, joint_name=joint_name
        )

    def attach_joint(
        self,
        joint_name,
        child_link,
        *,
        joint_type="revolute",
        axis=(0, 0, 1),
        origin=None,
        limit=None,
        initial=0.0,
        effort=None,
        velocity=None,
        damping=None,
        friction=None,
    ) -> Asset:
        """Low-level joint: ``axis`` is in the **parent** frame; returns the child link."""
        func = "attach_joint"
        if isinstance(child_link, str):
            raise DslTypeError(
                f"{func}: child_link must be the Asset to attach (attach_joint attaches it itself), got the "
                f"name {child_link!r}; to put a joint on a part that is already attached, call "
                f"asset.revolute({child_link!r}, ...) (limit=None makes it continuous), .prismatic or .fixed"
            )
        replacing = joint_name if isinstance(joint_name, str) and joint_name in self._joints else None
        # The attached part of that very name may become the joint's link, as revolute() allows.
        own_part = isinstance(joint_name, str) and self._parts.get(joint_name) is child_link
        self._check_new_child_name(joint_name, func, allow=joint_name if own_part else replacing)
        if self._boolean is not None:
            raise DslArgumentError(f"{func}: {self._label!r} is a boolean result; joints go on a container")
        joint = Joint(joint_name, joint_type, axis, origin, limit, initial, effort, velocity, damping, friction)
        child = self._asset_argument(child_link, func, "child_link", default_label=joint_name)
        part_name = next((n for n, c in self._parts.items() if c is child), None)
        if part_name is not None:  # one of our own parts becomes the link: move it, do not copy
            del self._parts[part_name]
            child._parent = None
        if replacing is not None:  # re-specifying an existing joint may keep its child
            self._joints.pop(replacing).child._parent = None
        child = self._adopt(child)
        self._joints[joint_name] = joint.bound(child, self, self._touch)
        self._touch()
        return child

    def _ergonomic_joint(
        self,
        joint_type: str,
        child: Any,
        *,
        axis: Any,
        limit: Any,
        origin: Any,
        initial: float,
        joint_name: str | None = None,
        effort: float | None = None,
        velocity: float | None = None,
        towards: Any = None,
        damping: float | None = None,
        friction: float | None = None,
    ) -> Asset:
        """``revolute``/``prismatic``/``fixed``: ``child`` is a part name or an
        Asset, ``axis`` is in the joint frame."""
        func = f"Asset.{joint_type}"
        frame = as_origin(origin, func)
        parent_axis = frame[:3, :3] @ parse_axis(axis, "axis", func)
        if isinstance(child, str):
            name = child
            if name not in self._parts and name not in self._joints:
                names = list(children_of(self))
                raise DslLookupError(
                    f"{func}: {self._label!r} has no part {name!r} to joint; parts are {names}"
                    f"{suggest(name, names)} (attach it first or pass the Asset with joint_name=)"
                )
            link = self._parts[name] if name in self._parts else self._joints[name].child
            joint_name = name if joint_name is None else joint_name
        else:
            link = self._asset_argument(child, func, "child")
            if joint_name is None:
                raise DslTypeError(f"{func}: joint_name= is required when child is an Asset")
            name = next((n for n, c in children_of(self).items() if c is link), None)
        if towards is not None:
            parent_axis = self._toward(parent_axis, frame, towards, link, func)
        # Validate everything before touching the tree, so a bad call changes nothing.
        Joint(joint_name, joint_type, parent_axis, frame, limit, initial, effort, velocity, damping, friction)
        if name is not None and name != joint_name:  # renaming: free the old name first
            self._check_new_child_name(joint_name, func)
            self._release(name)
        elif name is not None and name in self._parts:
            del self._parts[name]
            link._parent = None
        return self.attach_joint(
            joint_name,
            link,
            joint_type=joint_type,
            axis=parent_axis,
            origin=frame,
            limit=limit,
            initial=initial,
            effort=effort,
            velocity=velocity,
            damping=damping,
            friction=friction,
        )

    def _toward(self, axis: np.ndarray, frame: np.ndarray, towards: Any, link: Asset, func: str) -> np.ndarray:
        """Flip ``axis`` so that it points from the joint origin toward ``towards``."""
        if isinstance(towards, str):
            key = towards.strip()
            siblings = {n: c for n, c in children_of(self).items() if c is not link}
            if key.lower() in ("origin", "parent", "parent_origin"):
                target = np.zeros(3)
            elif key in siblings:
                target = box_center(siblings[key])
            else:
                names = list(siblings)
                raise DslLookupError(
                    f"{func}: towards={towards!r} names no sibling; use 'origin', a sibling name "
                    f"{names}, an Asset or a point{suggest(key, names)}"
                )
        elif isinstance(towards, JointBuilding):  # every Asset is one
            target = box_center(towards)
        else:
            target = as_vec3(towards, "towards", func)
        return -axis if float(axis @ (target - frame[:3, 3])) < 0 else axis
