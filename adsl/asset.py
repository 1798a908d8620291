"""The asset tree: named geometry parts, jointed children, labels, colours, densities.

An :class:`Asset` is a node with

* at most one solid of its own (a primitive, see :mod:`adsl.primitives`, or a
  boolean, see :mod:`adsl.booleans`);
* ordered, uniquely named **parts** (rigidly attached children);
* ordered, uniquely named **joints**, each carrying a child Asset that moves
  as its own link (see :mod:`adsl.joints`).

Every coordinate in one tree is in the same frame: the zero-pose
(construction) frame of the tree's root. Joints never rebase their child;
link frames are derived when the tree is evaluated, so nested joints can be
created in any order.

Hierarchy, joint and appearance methods mutate the receiver; every derived
value (bounds, solids, the evaluated Scene) is cached on the node and dropped
when the node or anything below it changes.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from adsl.axes import alpha01, color3, is_number, suggest
from adsl.errors import DslArgumentError, DslLookupError, DslTypeError

if TYPE_CHECKING:
    from adsl.joints import Joint

__all__ = ["Asset", "concat_shapes", "set_link_color", "get_link_rgba", "set_density", "ensure_asset"]

# Instance fields owned by Asset itself; everything else in __dict__ belongs to
# user subclasses and is carried over (with Asset references remapped) by copies.
_INTERNAL = frozenset(
    ("_label", "_primitive", "_boolean", "_parts", "_joints", "_link_color",
     "_link_alpha", "_density", "_material", "_parent", "_cache")
)  # fmt: skip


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


class Asset:
    """A hierarchical geometry container with uniquely named parts and joints.

    ``Asset(label)`` is an empty container. Subclasses build themselves in
    ``__init__`` after calling ``super().__init__(label=...)``.
    """

    def __init__(self, label: str = "Asset", material: str | None = None) -> None:
        if not isinstance(label, str):
            raise DslTypeError(f"Asset: label must be a string, got {label!r}")
        from adsl.materials import material_name

        self._material: str | None = material_name(material, label)  # preset for the solids below
        self._label = label
        self._primitive = None  # adsl.primitives.Primitive | None
        self._boolean: str | None = None  # union | intersection | difference | xor
        self._parts: dict[str, Asset] = {}
        self._joints: dict[str, Joint] = {}
        self._link_color: tuple[float, float, float] | None = None
        self._link_alpha: float | None = None
        self._density: float | None = None  # kg/m^3 for the solids below; None: inherited
        self._parent: Asset | None = None
        self._cache: dict[Any, Any] = {}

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
        if self._primitive is not None:
            return self._primitive.kind
        return "boolean" if self._boolean else "group"

    @_view
    def is_solid(self) -> bool:
        """True for a primitive or boolean node (one leaf solid of the Scene)."""
        return is_solid(self)

    def __getitem__(self, name: str) -> Asset:
        children = _children(self)
        if name in children:
            return children[name]
        raise DslLookupError(self._missing(name, children))

    def __iter__(self):
        raise TypeError(
            f"{type(self).__name__} is not iterable; use .parts / .joints (or a list of shapes)"
        )

    def __contains__(self, name: object) -> bool:
        return name in self._parts or name in self._joints

    def __getattr__(self, name: str) -> Any:
        # Only reached when normal lookup fails: expose children as attributes.
        if name.startswith("_"):
            if name in _INTERNAL:
                raise AttributeError(
                    f"{type(self).__name__} is not initialised: call "
                    f"super().__init__(label=...) first in its __init__"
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
        return (
            f"{self._label!r} has no child {name!r}; children are {names}{suggest(name, names)}"
        )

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
        if name in self._parts:
            child = self._parts.pop(name)
        elif name in self._joints:
            child = self._joints.pop(name).child
        else:
            raise DslLookupError(f"detach_part: {self._missing(name, _children(self))}")
        child._parent = None
        if self.__dict__.get(name) is child:
            del self.__dict__[name]
        self._touch()
        return child

    def detach_joint(self, name: str) -> Asset:
        """Remove the joint ``name`` and return its child link, unparented."""
        if name not in self._joints:
            names = list(self._joints)
            raise DslLookupError(
                f"detach_joint: {self._label!r} has no joint {name!r}; joints are {names}"
                f"{suggest(name, names)}"
            )
        return self.detach_part(name)

    def copy(self) -> Asset:
        """A deep copy of this subtree (same classes, joints and attributes), unparented."""
        return rebuild(self, None)

    def __copy__(self) -> Asset:
        return rebuild(self, None)

    def __deepcopy__(self, memo: dict) -> Asset:
        return rebuild(self, None)

    def _check_new_child_name(self, name: Any, func: str, *, allow: str | None = None) -> None:
        if not isinstance(name, str) or not name.strip():
            raise DslTypeError(f"{func}: name must be a non-empty string, got {name!r}")
        if "/" in name:
            raise DslArgumentError(
                f"{func}: name {name!r} must not contain '/' (it separates path segments)"
            )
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
                raise DslArgumentError(
                    f"cannot attach {shape._label!r} below itself (the tree would contain a cycle)"
                )
            node = node._parent
        if shape._parent is not None:
            shape = rebuild(shape, None)
        shape._parent = self
        return shape

    def _touch(self) -> None:
        """Drop cached derived values here and in every ancestor."""
        node: Asset | None = self
        while node is not None:
            node._cache.clear()
            node = node._parent

    # -- joints (mutating; implemented in adsl.joints) -------------------------
    def revolute(self, child, *, axis=(0, 0, 1), limit=(-math.pi, math.pi), origin=(0, 0, 0),
                 initial=0.0, joint_name=None, effort=None, velocity=None) -> Asset:
        """Joint ``child`` (a part name or an Asset) by a hinge; returns the child link.

        ``axis`` is in the joint frame (``origin``'s rotation applied); angles in
        radians; ``limit=None`` or ``(-inf, inf)`` makes it continuous.
        """
        from adsl.joints import ergonomic_joint

        return ergonomic_joint(self, "revolute", child, axis=axis, limit=limit, origin=origin,
                               initial=initial, joint_name=joint_name, effort=effort,
                               velocity=velocity)

    def prismatic(self, child, *, axis=(0, 0, 1), limit=(0.0, 1.0), origin=None, initial=0.0,
                  towards=None, joint_name=None, effort=None, velocity=None) -> Asset:
        """Joint ``child`` by a slider along ``axis`` (joint frame); returns the child link.

        ``towards`` (a sibling name, an Asset, a point or ``'origin'``) flips the
        axis so positive motion heads toward that target.
        """
        from adsl.joints import ergonomic_joint

        return ergonomic_joint(self, "prismatic", child, axis=axis, limit=limit, origin=origin,
                               initial=initial, joint_name=joint_name, effort=effort,
                               velocity=velocity, towards=towards)

    def fixed(self, child, *, joint_name=None, origin=None) -> Asset:
        """Make ``child`` its own rigidly fixed link; returns the child link."""
        from adsl.joints import ergonomic_joint

        return ergonomic_joint(self, "fixed", child, axis=(0, 0, 1), limit=None, origin=origin,
                               initial=0.0, joint_name=joint_name)

    def attach_joint(self, joint_name, child_link, *, joint_type="revolute", axis=(0, 0, 1),
                     origin=None, limit=None, initial=0.0, effort=None,
                     velocity=None) -> Asset:
        """Low-level joint: ``axis`` is in the **parent** frame; returns the child link."""
        from adsl.joints import attach_joint

        return attach_joint(self, joint_name, child_link, joint_type=joint_type, axis=axis,
                            origin=origin, limit=limit, initial=initial, effort=effort,
                            velocity=velocity)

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


def is_solid(node: Asset) -> bool:
    """True for a primitive or boolean node."""
    return node._primitive is not None or node._boolean is not None


def _children(node: Asset) -> dict[str, Asset]:
    return {**node._parts, **{n: j.child for n, j in node._joints.items()}}


def ensure_asset(shape: Any, func: str, name: str = "shape", *, default_label: str = "Empty") -> Asset:
    """``shape`` as an Asset (``None`` becomes an empty one), else ``TypeError``."""
    if shape is None:
        return Asset(default_label)
    if not isinstance(shape, Asset):
        raise DslTypeError(
            f"{func}: {name} must be an Asset (e.g. Cube(...) or a container), got "
            f"{type(shape).__name__} {shape!r:.80}"
        )
    return shape


def iter_nodes(node: Asset, *, joints: bool = True) -> Iterable[Asset]:
    """Depth-first pre-order over a subtree (operands and joint children included)."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        kids = list(n._parts.values())
        if joints:
            kids += [j.child for j in n._joints.values()]
        stack.extend(reversed(kids))


def concat_shapes(shapes: Iterable[Asset], *, label: str | None = None) -> Asset:
    """A new container holding ``shapes`` as parts ``part_0``, ``part_1``, ..."""
    out = Asset("Concatenated" if label is None else label)
    for i, shape in enumerate(shapes):
        out.attach_part(f"part_{i}", ensure_asset(shape, "concat_shapes", f"shapes[{i}]"))
    return out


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
        if n._primitive is not None:
            prim = n._primitive
            return (*prim.color, 1.0 if prim.alpha is None else prim.alpha)
    return (0.7, 0.7, 0.7, 1.0)


# -- material --------------------------------------------------------------
_DENSITY_EXAMPLES = "wood ~600, water 1000, aluminium ~2700, steel ~7850"


def set_density(shape: Asset, density: float) -> Asset:
    """A copy of ``shape`` whose solids weigh ``density`` kg/m^3, except those
    below that already have their own (the nearest setting wins)."""
    shape = ensure_asset(shape, "set_density")
    if not is_number(density):
        raise DslTypeError(
            f"set_density: density must be a number in kg/m^3 ({_DENSITY_EXAMPLES}), got {density!r}"
        )
    value = float(density)
    if not (math.isfinite(value) and value > 0):
        raise DslArgumentError(
            f"set_density: density must be a finite number > 0 in kg/m^3 ({_DENSITY_EXAMPLES}), "
            f"got {density!r}"
        )
    out = rebuild(shape, None)
    out._density = value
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
    for _old_id, new in memo.items():
        for key, value in list(new.__dict__.items()):
            if key not in _INTERNAL:
                new.__dict__[key] = _remap(value, memo)
    out._parent = None
    return out


def _rebuild(node: Asset, matrix: np.ndarray | None, memo: dict[int, Asset]) -> Asset:
    new = object.__new__(type(node))
    memo[id(node)] = new
    for key, value in node.__dict__.items():
        if key not in _INTERNAL:
            new.__dict__[key] = value
    new._label = node._label
    new._boolean = node._boolean
    new._link_color = node._link_color
    new._link_alpha = node._link_alpha
    new._density = node._density
    new._material = node._material
    new._parent = None
    new._primitive = (
        node._primitive if matrix is None or node._primitive is None
        else node._primitive.transformed(matrix)
    )
    new._parts = {}
    for name, child in node._parts.items():
        c = _rebuild(child, matrix, memo)
        c._parent = new
        new._parts[name] = c
    new._joints = {}
    for name, joint in node._joints.items():
        c = _rebuild(joint.child, matrix, memo)
        c._parent = new
        new._joints[name] = joint.rebuilt(c, new, matrix)
    new._cache = _carry_cache(node._cache, matrix)
    return new


def _carry_cache(cache: dict, matrix: np.ndarray | None) -> dict:
    """Derived values that stay valid (plain copy) or are cheap to map (a
    transformed boolean solid is the old solid transformed)."""
    out = {}
    for key, value in cache.items():
        if isinstance(key, tuple) and key[0] == "solid":
            out[key] = value if matrix is None else value.transformed(matrix)
        elif matrix is None and key == "bounds":
            out[key] = value
    return out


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
