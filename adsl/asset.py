"""The asset tree: named geometry parts, jointed children, labels, colours, densities.

An :class:`Asset` is a node with

* at most one leaf solid of its own (a primitive, see :mod:`adsl.primitives`,
  or a boolean, see :mod:`adsl.booleans`);
* ordered, uniquely named **parts** (rigidly attached children);
* ordered, uniquely named **joints**, each carrying a child Asset that moves
  as its own link (see :mod:`adsl.joints` for the joint values).

Every coordinate in one tree is in the same frame: the zero-pose
(construction) frame of the tree's root. Joints never rebase their child;
link frames are derived when the tree is evaluated, so nested joints can be
created in any order.

This module owns the tree: every edit of a node's fields goes through it (or
the in-place edits it inherits from :mod:`adsl.editing`) and bumps the
version numbers :mod:`adsl.derived` keys its cache by.

A leaf solid is any object with the **leaf protocol**: ``kind`` (a string),
``boolean_mode`` (``None`` except for booleans), ``transformed(matrix)`` and
``leaf_bounds(node, pose)``, ``leaf_support(node, directions, pose)``,
``leaf_piece(node, pose, tolerance)``, ``leaf_part(node, pose, tolerance)``.
:class:`adsl.primitive_leaf.Primitive` and :class:`adsl.csg.BooleanLeaf`
implement it; a new kind of solid implements it and is found everywhere.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from adsl import derived
from adsl.axes import alpha01, color3, is_number, suggest
from adsl.editing import InPlaceEditing
from adsl.errors import DslArgumentError, DslLookupError, DslTypeError
from adsl.jointing import JointBuilding
from adsl.joints import Joint
from adsl.materials import material as material_preset
from adsl.materials import material_name
from adsl.walks import children_of, iter_nodes

__all__ = ["Asset", "concat_shapes", "set_link_color", "get_link_rgba", "set_density", "set_material", "ensure_asset"]

# The tree's own fields; every other instance attribute belongs to a user
# subclass and is carried over (with Asset references remapped) by copies.
_TREE = ("_parts", "_joints", "_parent", "_leaf", "_version", "_derived")
_INTERNAL = frozenset((*_TREE, "_label", "_link_color", "_link_alpha", "_density", "_material", "_textures"))


class _view:
    """A read-only computed attribute that an instance attribute of the same
    name may shadow (so a subclass writing ``self.parts = [...]`` still works;
    the library itself only reads the private fields)."""

    def __init__(self, func):
        self.func = func
        self.__doc__ = func.__doc__

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, owner=None):
        return self if obj is None else self.func(obj)


class Asset(InPlaceEditing, JointBuilding):
    """A hierarchical geometry container with uniquely named parts and joints.

    ``Asset(label)`` is an empty container. Subclasses build themselves in
    ``__init__`` after calling ``super().__init__(label=...)``.
    """

    def __init__(self, label: str = "Asset", material: str | None = None) -> None:
        if not isinstance(label, str):
            raise DslTypeError(f"Asset: label must be a string, got {label!r}")
        self._material: str | None = material_name(material, label)  # preset for the solids below
        self._label = label
        self._leaf = None  # the leaf solid (see the module docstring) or None
        self._parts: dict[str, Asset] = {}
        self._joints: dict[str, Joint] = {}
        self._link_color: tuple[float, float, float] | None = None
        self._link_alpha: float | None = None
        self._density: float | None = None  # kg/m^3 for the solids below; None: inherited
        self._textures: tuple = ()  # adsl.scene.Texture pictures on the solids below (adsl.textures)
        self._parent: Asset | None = None
        self._version = 0

    # -- identity and introspection -----------------------------------------
    @property
    def label(self) -> str:
        """Human-readable label (the Scene records it for every node)."""
        return self._label

    @label.setter
    def label(self, value: str) -> None:
        if not isinstance(value, str):
            raise DslTypeError(f"Asset.label must be a string, got {value!r}")
        self._label = value
        self._touch()

    @property
    def _primitive(self):
        """The node's primitive solid (``adsl.primitive_leaf.Primitive``) or None."""
        leaf = self._leaf
        return leaf if leaf is not None and leaf.boolean_mode is None else None

    @property
    def _boolean(self) -> str | None:
        """``'union'``, ``'intersection'``, ``'difference'``, ``'xor'`` or None."""
        return None if self._leaf is None else self._leaf.boolean_mode

    @_view
    def parts(self) -> Mapping[str, Asset]:
        """Read-only ordered mapping of part name -> rigidly attached child."""
        return MappingProxyType(self._parts)

    @_view
    def joints(self) -> Mapping[str, Joint]:
        """Read-only ordered mapping of joint name -> :class:`Joint` (``.child`` is the link)."""
        return MappingProxyType(self._joints)

    @_view
    def joint_children(self) -> dict[str, Asset]:
        """Joint name -> child Asset (a new dict)."""
        return {name: j.child for name, j in self._joints.items()}

    @_view
    def children(self) -> dict[str, Asset]:
        """Every direct child, parts first then joint children (a new dict)."""
        return {**self._parts, **self.joint_children}

    @_view
    def parent(self) -> Asset | None:
        """The node this one is attached to (as a part, operand or joint child)."""
        return self._parent

    @_view
    def kind(self) -> str:
        """``'cube'``, ``'sphere'``, ``'cylinder'``, ``'cone'``, ``'rounded_cube'``, ``'boolean'`` or ``'group'``."""
        return "group" if self._leaf is None else self._leaf.kind

    @_view
    def is_solid(self) -> bool:
        """True for a primitive or boolean node (one leaf solid of the Scene)."""
        return self._leaf is not None

    def __getitem__(self, name: str) -> Asset:
        """The child ``name``, or the node at a path below this one
        (``scene["books/row/part_16"]``: part and joint names joined by ``/``,
        as checks and the Scene name parts)."""
        children = children_of(self)
        if name in children:
            return children[name]
        if isinstance(name, str) and "/" in name.strip("/"):
            node: Asset = self
            for i, segment in enumerate(name.strip("/").split("/")):
                kids = children_of(node)
                if segment not in kids:
                    where = "/".join(name.strip("/").split("/")[:i]) or "the root"
                    raise DslLookupError(f"path {name!r}: below {where}, {node._missing(segment, kids)}")
                node = kids[segment]
            return node
        raise DslLookupError(self._missing(name, children))

    def __iter__(self):
        raise TypeError(f"{type(self).__name__} is not iterable; use .parts / .joints (or a list of shapes)")

    def __contains__(self, name: object) -> bool:
        return name in self._parts or name in self._joints

    def __getattr__(self, name: str) -> Any:
        # Only reached when normal lookup fails: expose children as attributes.
        if name.startswith("_"):
            if name in _INTERNAL:
                raise AttributeError(
                    f"{type(self).__name__} is not initialised: call super().__init__(label=...) first in its __init__"
                )
            raise AttributeError(name)
        d = self.__dict__
        if name in d.get("_parts", ()):
            return d["_parts"][name]
        if name in d.get("_joints", ()):
            return d["_joints"][name].child
        names = list(d.get("_parts", ())) + list(d.get("_joints", ()))
        raise AttributeError(
            f"{type(self).__name__} {d.get('_label', '')!r} has no attribute or child {name!r}; "
            f"children are {names}{suggest(name, names)}"
        )

    def __repr__(self) -> str:
        if self._primitive is not None:
            return f"{type(self).__name__}({self._primitive.describe()})"
        bits = [repr(self._label)]
        if self._boolean:
            bits.append(f"boolean={self._boolean!r}")
        if self._parts:
            bits.append(f"parts={list(self._parts)}")
        if self._joints:
            bits.append(f"joints={list(self._joints)}")
        return f"{type(self).__name__}({', '.join(bits)})"

    def _missing(self, name: str, children: Mapping[str, Any]) -> str:
        names = list(children)
        return f"{self._label!r} has no child {name!r}; children are {names}{suggest(name, names)}"

    # -- hierarchy (mutating) -------------------------------------------------
    def attach_part(self, name: str, shape: Asset | None = None) -> Asset:
        """Attach ``shape`` as the rigid part ``name`` and return the attached part.

        Mutates the receiver. A shape that already has a parent is copied first
        (so one object never sits in two places). Raises ``ValueError`` if the
        name is already used by a part or joint of this node.
        """
        self._check_new_child_name(name, "attach_part")
        if self._boolean is not None:
            raise DslArgumentError(
                f"attach_part: {self._label!r} is a boolean result (one solid); attach "
                f"{name!r} to a container instead, e.g. group = Asset(); "
                f"group.attach_part('solid', result); group.attach_part({name!r}, part)"
            )
        child = self._adopt(ensure_asset(shape, "attach_part", "shape", default_label=name))
        self._parts[name] = child
        self._touch()
        return child

    def detach_part(self, name: str) -> Asset:
        """Remove the part (or jointed child) ``name`` and return it, unparented."""
        if name not in self._parts and name not in self._joints:
            raise DslLookupError(f"detach_part: {self._missing(name, children_of(self))}")
        return self._release(name)

    def detach_joint(self, name: str) -> Asset:
        """Remove the joint ``name`` and return its child link, unparented."""
        if name not in self._joints:
            names = list(self._joints)
            raise DslLookupError(
                f"detach_joint: {self._label!r} has no joint {name!r}; joints are {names}{suggest(name, names)}"
            )
        return self._release(name)

    def copy(self) -> Asset:
        """A deep copy of this subtree (same classes, joints and attributes), unparented."""
        return rebuild(self, None)

    def __copy__(self) -> Asset:
        return rebuild(self, None)

    def __deepcopy__(self, memo: dict) -> Asset:
        return rebuild(self, None)

    # -- appearance ------------------------------------------------------------
    def set_link_color(self, color=(1.0, 1.0, 1.0), *, alpha: float = 1.0) -> Asset:
        """Set this node's link colour (used for link-level exports); returns self."""
        self._link_color = color3(color, "color", "set_link_color")
        self._link_alpha = alpha01(alpha, "alpha", "set_link_color")
        if self._link_alpha is None:
            raise DslTypeError("set_link_color: alpha must be a number in [0, 1], got None")
        self._touch()
        return self

    def get_link_rgba(self) -> tuple[float, float, float, float]:
        """The link colour if set, else the colour of this link's first solid
        (jointed children are other links), else light grey."""
        return link_rgba(self)

    # -- the internal tree API (every edit of the fields above is here) --------
    def _set_leaf(self, leaf: Any) -> None:
        """Make this node the leaf solid ``leaf`` (constructors of leaf kinds)."""
        self._leaf = leaf
        self._touch()

    def _check_new_child_name(self, name: Any, func: str, *, allow: str | None = None) -> None:
        if not isinstance(name, str) or not name.strip():
            raise DslTypeError(f"{func}: name must be a non-empty string, got {name!r}")
        if "/" in name:
            raise DslArgumentError(f"{func}: name {name!r} must not contain '/' (it separates path segments)")
        if name != allow and (name in self._parts or name in self._joints):
            what = "part" if name in self._parts else "joint"
            raise DslArgumentError(
                f"{func}: {self._label!r} already has a {what} named {name!r}; names must be "
                f"unique among a parent's children: choose another name or detach_part({name!r}) first"
            )

    def _adopt(self, shape: Asset) -> Asset:
        """Take ownership of ``shape``: copy it when it already has a parent."""
        node: Asset | None = self
        while node is not None:
            if node is shape:
                raise DslArgumentError(f"cannot attach {shape._label!r} below itself (the tree would contain a cycle)")
            node = node._parent
        if shape._parent is not None:
            shape = rebuild(shape, None)
        shape._parent = self
        return shape

    def _asset_argument(self, value: Any, func: str, name: str, *, default_label: str = "Empty") -> Asset:
        """:func:`ensure_asset` for the inherited methods, whose modules cannot import this one."""
        return ensure_asset(value, func, name, default_label=default_label)

    def _release(self, name: str) -> Asset:
        """Remove the part or joint child ``name`` and return it, unparented."""
        child = self._parts.pop(name) if name in self._parts else self._joints.pop(name).child
        child._parent = None
        if self.__dict__.get(name) is child:
            del self.__dict__[name]
        self._touch()
        return child

    def _touch(self) -> None:
        """A new version of this node and of every ancestor (their derived values are stale)."""
        node: Asset | None = self
        while node is not None:
            node._version += 1
            node = node._parent


def is_solid(node: Asset) -> bool:
    """True for a primitive or boolean node."""
    return node._leaf is not None


def ensure_asset(shape: Any, func: str, name: str = "shape", *, default_label: str = "Empty") -> Asset:
    """``shape`` as an Asset (``None`` becomes an empty one), else ``TypeError``."""
    if shape is None:
        return Asset(default_label)
    if not isinstance(shape, Asset):
        raise DslTypeError(
            f"{func}: {name} must be an Asset (e.g. Cube(...) or a container), got {type(shape).__name__} {shape!r:.80}"
        )
    return shape


def concat_shapes(shapes: Iterable[Asset], *, label: str | None = None) -> Asset:
    """A new container holding ``shapes`` as parts ``part_0``, ``part_1``, ..."""
    out = Asset("Concatenated" if label is None else label)
    for i, shape in enumerate(shapes):
        out.attach_part(f"part_{i}", ensure_asset(shape, "concat_shapes", f"shapes[{i}]"))
    return out


# -- appearance and material ----------------------------------------------------
def set_link_color(asset: Asset, color=(1.0, 1.0, 1.0), *, alpha: float = 1.0) -> Asset:
    """Function form of :meth:`Asset.set_link_color`."""
    return ensure_asset(asset, "set_link_color", "asset").set_link_color(color, alpha=alpha)


def get_link_rgba(asset: Asset) -> tuple[float, float, float, float]:
    """Function form of :meth:`Asset.get_link_rgba`."""
    return link_rgba(ensure_asset(asset, "get_link_rgba", "asset"))


def link_rgba(node: Asset) -> tuple[float, float, float, float]:
    if node._link_color is not None:
        return (*node._link_color, float(node._link_alpha))
    for n in iter_nodes(node, joints=False):  # jointed children are other links
        prim = n._primitive
        if prim is not None:
            return (*prim.color, 1.0 if prim.alpha is None else prim.alpha)
    return (0.7, 0.7, 0.7, 1.0)


_DENSITY_EXAMPLES = "wood ~600, water 1000, aluminium ~2700, steel ~7850"


def set_density(shape: Asset, density: float) -> Asset:
    """A copy of ``shape`` whose solids weigh ``density`` kg/m^3, except those
    below that already have their own (the nearest setting wins)."""
    shape = ensure_asset(shape, "set_density")
    if not is_number(density):
        raise DslTypeError(f"set_density: density must be a number in kg/m^3 ({_DENSITY_EXAMPLES}), got {density!r}")
    value = float(density)
    if not (math.isfinite(value) and value > 0):
        raise DslArgumentError(
            f"set_density: density must be a finite number > 0 in kg/m^3 ({_DENSITY_EXAMPLES}), got {density!r}"
        )
    out = rebuild(shape, None)
    out._density = value
    out._touch()
    return out


def set_material(shape: Asset, name: str) -> Asset:
    """A copy of ``shape`` whose solids are made of the preset ``name``, except
    those below with a material of their own (an explicit ``set_density`` or
    colour still wins over the preset's)."""
    shape = ensure_asset(shape, "set_material")
    preset = material_preset(name, "set_material")
    out = rebuild(shape, None)
    out._material = preset.name
    out._touch()
    return out


def solid_density(node: Asset, inherited: float | None) -> float | None:
    """The density of the solid ``node``: its own, else (for a boolean) its
    first operand's, as a boolean's colour is, else ``inherited``."""
    n: Asset | None = node
    while n is not None:
        if n._density is not None:
            return n._density
        n = next(iter(n._parts.values()), None)
    return inherited


# -- copying and transforming whole trees -------------------------------------
def rebuild(node: Asset, matrix: np.ndarray | None) -> Asset:
    """A new tree equal to ``node``'s, with every coordinate mapped by ``matrix``
    (``None``: a plain copy). User attributes referring to nodes of the tree
    are remapped to the new nodes; the inputs are never touched."""
    memo: dict[int, Asset] = {}
    out = _rebuild(node, matrix, memo)
    for new in memo.values():
        for key, value in list(new.__dict__.items()):
            if key not in _INTERNAL:
                new.__dict__[key] = _remap(value, memo)
    out._parent = None
    return out


def translated(shape: Asset, delta: np.ndarray) -> Asset:
    """``shape`` moved by the (checked) vector ``delta``, its cached box moved along."""
    m = np.eye(4)
    m[:3, 3] = delta
    out = rebuild(shape, m)
    derived.carry_translated_bounds(shape, out, m[:3, 3])
    return out


def _rebuild(node: Asset, matrix: np.ndarray | None, memo: dict[int, Asset]) -> Asset:
    new = object.__new__(type(node))
    memo[id(node)] = new
    new.__dict__.update({k: v for k, v in node.__dict__.items() if k not in _TREE})
    leaf = node._leaf
    new._leaf = leaf if matrix is None or leaf is None else leaf.transformed(matrix)
    if matrix is not None and node._textures:  # pictures stay where they were put on the surface
        new._textures = tuple(t.moved(matrix) for t in node._textures)
    new._parent = None
    new._version = 0
    new._parts = {}
    for name, child in node._parts.items():
        c = _rebuild(child, matrix, memo)
        c._parent = new
        new._parts[name] = c
    new._joints = {}
    for name, joint in node._joints.items():
        c = _rebuild(joint.child, matrix, memo)
        c._parent = new
        new._joints[name] = (joint if matrix is None else joint.transformed(matrix)).bound(c, new, new._touch)
    derived.carry(node, new, matrix)
    return new


def _remap(value: Any, memo: dict[int, Asset]) -> Any:
    if isinstance(value, Asset):
        return memo.get(id(value), value)
    if isinstance(value, list):
        return [_remap(v, memo) for v in value]
    if isinstance(value, tuple) and not hasattr(value, "_fields"):
        return tuple(_remap(v, memo) for v in value)
    if isinstance(value, dict):
        return {k: _remap(v, memo) for k, v in value.items()}
    return value
