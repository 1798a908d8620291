"""Editing a built tree in place: :meth:`Asset.move_part` and :meth:`Asset.resize_part`.

A correction (a leg 4 mm short, a handle on the wrong side) is applied to
the nodes the program already holds, keeping every joint, joint origin and
child, instead of rebuilding the tree. :class:`adsl.asset.Asset` inherits
these methods; they only use the tree's own fields, so this module needs no
import of :mod:`adsl.asset` (nor of :mod:`adsl.bounds`, which imports it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from adsl.axes import as_vec3, finite, is_number, parse_axis, rotation3
from adsl.errors import DslArgumentError, DslTypeError
from adsl.walks import box_center, children_of, iter_nodes

if TYPE_CHECKING:
    from adsl.asset import Asset

__all__ = ["InPlaceEditing"]


class InPlaceEditing:
    """The in-place editing methods of :class:`adsl.asset.Asset`."""

    def move_part(
        self,
        path: str,
        offset: Any = (0.0, 0.0, 0.0),
        *,
        axis: Any = None,
        angle: float | None = None,
        center: Any = None,
    ) -> Asset:
        """Move the node at ``path`` (a part, a container or a jointed link,
        ``"door/handle"``) in place by ``offset``, after turning it by ``angle``
        degrees about ``axis`` through ``center`` (default: its box centre).
        Everything below it moves along: its parts, the joints inside it and,
        for a jointed link, the joint that holds it (origin and axis), so no
        joint is lost. Returns the moved node (the same object)."""
        func = "move_part"
        node, parent, name = self._node_at(path, func)
        m = np.eye(4)
        if (axis is None) != (angle is None):
            raise DslTypeError(
                f"{func}: give axis= and angle= (degrees) together to turn it, got axis={axis!r}, angle={angle!r}"
            )
        if axis is not None:
            r = rotation3(parse_axis(axis, "axis", func), finite(angle, "angle", func))
            c = box_center(node) if center is None else as_vec3(center, "center", func)
            m[:3, :3], m[:3, 3] = r, c - r @ c
        m[:3, 3] += as_vec3(offset, "offset", func)
        return self._transform_in_place(node, parent, name, m)

    def resize_part(self, path: str, scale: Any, *, center: Any = None) -> Asset:
        """Scale the node at ``path`` in place by ``scale`` (a number or 3
        factors, each in [1/4, 4]) about ``center`` (default: its box centre),
        keeping its joints and children like :meth:`move_part`. Meant for a
        small correction (a leg 4 mm short); a larger change is a redesign."""
        func = "resize_part"
        node, parent, name = self._node_at(path, func)
        s = np.full(3, finite(scale, "scale", func)) if is_number(scale) else as_vec3(scale, "scale", func)
        if not np.all((s >= 0.25) & (s <= 4.0)):
            raise DslArgumentError(
                f"{func}: scale factors must each be in [0.25, 4] (a resize, not a redesign; "
                f"build the part at its new size instead), got {tuple(s.tolist())}"
            )
        c = box_center(node) if center is None else as_vec3(center, "center", func)
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = np.diag(s), c - s * c
        return self._transform_in_place(node, parent, name, m)

    def _node_at(self, path: Any, func: str) -> tuple[Asset, Asset | None, str | None]:
        """The node at ``path`` below this one, its parent and its name there."""
        if not isinstance(path, str) or not path.strip("/ "):
            raise DslTypeError(
                f"{func}: path must be a part path such as 'door/handle' (or '.' for this whole asset), got {path!r}"
            )
        if path.strip() == ".":
            return self, None, None
        node = self[path.strip("/")]
        parent = node._parent
        name = next((n for n, c in children_of(parent).items() if c is node), None) if parent is not None else None
        return node, parent, name

    def _transform_in_place(self, node: Asset, parent: Asset | None, name: str | None, m: np.ndarray) -> Asset:
        """Map every solid, joint origin and axis of ``node``'s subtree by ``m``,
        and the joint holding ``node`` when it is a jointed link, in place: the
        program's variables keep naming the same nodes."""
        for n in iter_nodes(node):
            if n._leaf is not None:
                n._leaf = n._leaf.transformed(m)
            for jname, joint in list(n._joints.items()):
                n._joints[jname] = joint.transformed(m).bound(joint.child, n, n._touch)
            n._version += 1
        if parent is not None and name in parent._joints:
            joint = parent._joints[name]
            parent._joints[name] = joint.transformed(m).bound(node, parent, parent._touch)
        node._touch()
        return node
