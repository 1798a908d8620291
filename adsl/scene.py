"""The evaluated asset as plain data: the one thing every consumer reads.

A :class:`Scene` is what an aDSL program *produces*. It holds no live
``Asset`` objects and no code: only numpy arrays, numbers and strings, so it
can cross the sandbox boundary, be stored on disk and be rendered, checked
and exported by trusted code.

Frames and poses
----------------
* World frame: ``+x`` right, ``+y`` into the screen (back), ``+z`` up.
* Every :class:`Part` mesh is in world coordinates **at the initial pose**
  (each joint at its ``initial`` value). ``Scene.posed(values)`` re-poses it.
* A :class:`Link` is one rigid body. The root link is called ``"base"``; any
  other link is named by the hierarchy path of the node a joint attaches.
* A :class:`JointSpec` follows the DSL's kinematics: the child link frame is
  ``parent_frame @ origin @ motion(q)``, where ``motion`` is a right-handed
  rotation by ``q`` radians (revolute / continuous) or a translation by ``q``
  (prismatic) along ``axis_local``. ``origin`` is expressed in the parent
  link frame; ``axis`` is stored in the parent link frame (as the DSL does)
  and ``axis_local`` is the same axis in the joint frame (as URDF wants).
  At ``q = 0`` every link frame is the world identity composed of origins,
  so the construction ("zero") pose places geometry where it was built.

Paths
-----
Parts are named by the chain of part names below the root, joined by ``/``
(``table/leg_1``). A link attached by a joint contributes the joint name as
its path segment (``lid``, ``cabinet/door``). When the root itself carries
geometry, that part's path is the root's label.
"""

from __future__ import annotations

import difflib
import io
import json
import math
import zipfile
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from adsl.axes import joint_motion
from adsl.choices import JOINT_TYPES, LIMIT_SLACK, PROJECTIONS
from adsl.errors import DslArgumentError, JointError

__all__ = ["Part", "Link", "JointSpec", "Scene", "Texture", "SCENE_FORMAT_VERSION", "PROJECTIONS"]

SCENE_FORMAT_VERSION = 1
ROOT_LINK = "base"
DEFAULT_DENSITY = 1000.0  # kg/m^3 (water) for a part without its own density


@dataclass(frozen=True, eq=False)
class Texture:
    """A picture on a part's surface (:mod:`adsl.textures` computes the UVs from it).

    ``frame`` maps texture space to the world at the initial pose: planar and
    box projections read ``(u, v)`` off its local coordinates, a cylindrical one
    ``u = 0.5 + turns * angle / 2pi`` about its local z and ``v`` = local z.
    A ``decal`` is one copy on the faces that face it (clipped to the unit
    square; the rest keeps the part's colour); otherwise the picture repeats
    over every face."""

    picture: np.ndarray  # (h, w, 4) uint8 sRGB + alpha, read-only; shared between parts
    projection: str  # planar | box | cylindrical
    frame: np.ndarray  # (4, 4) texture space -> world
    decal: bool = False
    turns: float = 1.0  # cylindrical: copies of the picture around the axis (a decal: 1 / its share)
    material: str | None = None  # a decal's own finish (a paper label on a metal can); None: the part's

    def __post_init__(self) -> None:
        if self.projection not in PROJECTIONS:
            raise ValueError(f"texture projection {self.projection!r} is not one of {PROJECTIONS}")
        frame = np.asarray(self.frame, dtype=np.float64).reshape(4, 4)
        object.__setattr__(self, "frame", frame)
        object.__setattr__(self, "turns", float(self.turns))

    def moved(self, matrix: np.ndarray) -> Texture:
        """The same picture carried along by the world move ``matrix``."""
        return replace(self, frame=np.asarray(matrix, dtype=np.float64) @ self.frame)


@dataclass(frozen=True, eq=False)
class Part:
    """One leaf solid: a primitive or an evaluated boolean, in world frame."""

    path: str
    link: str
    vertices: np.ndarray  # (n, 3) float64, world frame at the initial pose
    faces: np.ndarray  # (m, 3) int64, outward (counter-clockwise) winding
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    alpha: float = 1.0
    bounds: np.ndarray = field(default=None)  # (2, 3) exact world AABB of the solid
    kind: str = "mesh"  # cube | sphere | cylinder | cone | rounded_cube | boolean | mesh
    label: str = ""
    deviation: float = 0.0  # max distance between mesh and true surface
    density: float | None = None  # kg/m^3 from set_density; None: the consumer's default
    # Unit shape -> world (4, 4) of a primitive part at the initial pose (the unit cube
    # centred at 0, unit sphere, or unit cylinder z in [0, 1]); None for other parts.
    # Exporters turn it into exact collision shapes.
    primitive: np.ndarray | None = None
    material: str | None = None  # preset name (adsl.materials); its density is already in ``density``
    textures: tuple[Texture, ...] = ()  # bottom first; a later one covers what it claims

    def __post_init__(self) -> None:
        object.__setattr__(self, "textures", tuple(self.textures))
        v = np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        f = np.ascontiguousarray(self.faces, dtype=np.int64).reshape(-1, 3)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)
        if self.bounds is None:
            b = np.stack([v.min(axis=0), v.max(axis=0)]) if len(v) else np.zeros((2, 3))
        else:
            b = np.asarray(self.bounds, dtype=np.float64).reshape(2, 3)
        object.__setattr__(self, "bounds", b)
        object.__setattr__(self, "color", tuple(float(c) for c in self.color))
        object.__setattr__(self, "alpha", float(self.alpha))
        if self.density is not None:
            object.__setattr__(self, "density", float(self.density))
        if self.primitive is not None:
            m = np.asarray(self.primitive, dtype=np.float64)
            if m.shape != (4, 4) or not np.isfinite(m).all():
                raise ValueError(f"part {self.path!r}: primitive must be a finite 4x4 matrix, got shape {m.shape}")
            object.__setattr__(self, "primitive", m)

    @property
    def name(self) -> str:
        """The last path segment."""
        return self.path.rsplit("/", 1)[-1]

    @property
    def triangle_count(self) -> int:
        return int(len(self.faces))

    def trimesh(self):
        """This part as a ``trimesh.Trimesh`` (imported lazily)."""
        import trimesh

        return trimesh.Trimesh(self.vertices, self.faces, process=False)

    def volume(self) -> float:
        """Signed volume of the closed mesh (divergence theorem)."""
        if not len(self.faces):
            return 0.0
        tri = self.vertices[self.faces]
        return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


@dataclass(frozen=True)
class Link:
    """A rigid body: every part with this link name moves together."""

    name: str
    path: str  # hierarchy path of the node that starts the link ("" for base)
    parent_joint: str | None = None  # None for the root link


@dataclass(frozen=True, eq=False)
class JointSpec:
    """A joint between two links, with the DSL's kinematic meaning."""

    name: str
    joint_type: str  # revolute | continuous | prismatic | fixed
    parent: str  # parent link name
    child: str  # child link name
    origin: np.ndarray  # (4, 4) joint frame in the parent link frame (at zero pose)
    axis: np.ndarray  # (3,) unit axis in the parent link frame
    limit: tuple[float, float] | None = None  # None: continuous / fixed
    initial: float = 0.0
    effort: float | None = None
    velocity: float | None = None
    damping: float | None = None  # N*s/m or N*m*s/rad; None: the exporter's default
    friction: float | None = None  # N or N*m of dry joint friction; None: the exporter's default
    path: str = ""  # hierarchy path of the child node

    def __post_init__(self) -> None:
        if self.joint_type not in JOINT_TYPES:
            raise ValueError(f"joint {self.name!r}: joint_type {self.joint_type!r} is not one of {JOINT_TYPES}")
        object.__setattr__(self, "origin", np.asarray(self.origin, dtype=np.float64).reshape(4, 4))
        object.__setattr__(self, "axis", np.asarray(self.axis, dtype=np.float64).reshape(3))
        if self.limit is not None:
            object.__setattr__(self, "limit", (float(self.limit[0]), float(self.limit[1])))
        object.__setattr__(self, "initial", float(self.initial))

    @property
    def axis_local(self) -> np.ndarray:
        """The axis in the joint (child) frame: ``R_originᵀ · axis``."""
        return self.origin[:3, :3].T @ self.axis

    def motion(self, q: float) -> np.ndarray:
        """4x4 motion of the child frame at joint value ``q`` (joint frame)."""
        a = self.axis_local
        n = np.linalg.norm(a)
        return joint_motion(self.joint_type, a / n, q) if n > 0 else np.eye(4)


@dataclass(frozen=True, eq=False)
class Scene:
    """An evaluated asset: leaf parts, links, joints and node labels."""

    label: str
    parts: tuple[Part, ...]
    links: tuple[Link, ...] = (Link(ROOT_LINK, ""),)
    joints: tuple[JointSpec, ...] = ()
    labels: Mapping[str, str] = field(default_factory=dict)  # node path -> label ("" = root)
    units: str = "m"
    emptied: tuple[str, ...] = ()  # paths of boolean parts that left no solid (not in parts)

    def __post_init__(self) -> None:
        object.__setattr__(self, "parts", tuple(self.parts))
        object.__setattr__(self, "emptied", tuple(self.emptied))
        object.__setattr__(self, "links", tuple(self.links))
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "labels", dict(self.labels))

    # -- lookups -------------------------------------------------------
    def part(self, path: str) -> Part:
        for p in self.parts:
            if p.path == path:
                return p
        raise KeyError(f"no part {path!r}; parts are {[p.path for p in self.parts]}")

    def joint(self, name: str) -> JointSpec:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r}; joints are {[j.name for j in self.joints]}")

    def find_joint(self, name: str) -> JointSpec:
        """The joint called ``name``; a nested joint (``cabinet/drawer``) may also
        be named by its last segment (``drawer``) when that is unambiguous.
        Raises :class:`~adsl.errors.JointError` listing the closest names."""
        for j in self.joints:
            if j.name == name:
                return j
        short = [j for j in self.joints if j.name.rsplit("/", 1)[-1] == name]
        if len(short) == 1:
            return short[0]
        names = [j.name for j in self.joints]
        if len(short) > 1:
            raise JointError(f"joint {name!r} is ambiguous: it could be {', '.join(j.name for j in short)}")
        if not names:
            raise JointError(f"joint {name!r} does not exist: the asset has no joints")
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.3)
        raise JointError(
            f"joint {name!r} does not exist; "
            + (f"closest: {', '.join(close)}; " if close else "")
            + f"joints are {', '.join(names)}"
        )

    def resolve_joint_values(self, values: Mapping[str, Any], func: str | None = None) -> dict[str, float]:
        """``values`` keyed by full joint names, each checked: the one place that
        maps short and long joint names and checks limits (render, checks and the
        server all call it). Unknown, ambiguous or repeated names raise
        :class:`~adsl.errors.JointError`; a non-finite value or one outside the
        limit (by more than ``LIMIT_SLACK``) a ``DslArgumentError``. ``func``
        names the calling function in the messages (``render_views``); without
        it they are worded for an agent's tool call."""
        where = f"{func}: " if func else ""
        if not isinstance(values, Mapping):
            raise DslArgumentError(f"{where}joint_values must be a mapping of joint name to value, got {values!r}")
        names = [j.name for j in self.joints]
        out: dict[str, float] = {}
        for name, q in values.items():
            try:
                joint = self.find_joint(str(name))
            except JointError as exc:
                if sum(j.name.rsplit("/", 1)[-1] == str(name) for j in self.joints) > 1:
                    raise JointError(f"{where}joint_values[{name!r}]: {exc}; give the full name") from None
                raise JointError(where + _unknown_joint(str(name), names, func)) from None
            if joint.name in out:
                raise JointError(
                    f"{where}joint_values names joint {joint.name!r} twice (the last time as "
                    f"{name!r}); give each joint one value"
                )
            try:
                value = float(q)
            except (TypeError, ValueError):
                value = math.nan
            if not math.isfinite(value):
                raise DslArgumentError(f"{where}joint_values[{name!r}] must be a finite number, got {q!r}")
            if joint.limit is not None and not joint.limit[0] - LIMIT_SLACK <= value <= joint.limit[1] + LIMIT_SLACK:
                raise DslArgumentError(where + _outside_limit(str(name), joint, value, func))
            out[joint.name] = value
        return out

    @property
    def paths(self) -> list[str]:
        return [p.path for p in self.parts]

    @property
    def node_paths(self) -> list[str]:
        """Every node path: leaf parts and all their container prefixes."""
        seen: dict[str, None] = {}
        for p in self.parts:
            segments = p.path.split("/")
            for i in range(1, len(segments) + 1):
                seen.setdefault("/".join(segments[:i]), None)
        return list(seen)

    @property
    def is_empty(self) -> bool:
        return not any(len(p.faces) for p in self.parts)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) world AABB of all parts (exact boxes), zeros when empty."""
        if not self.parts:
            return np.zeros((2, 3))
        b = np.stack([p.bounds for p in self.parts])
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])

    @property
    def triangle_count(self) -> int:
        return sum(p.triangle_count for p in self.parts)

    # -- kinematics ----------------------------------------------------
    def joint_values(self, overrides: Mapping[str, float] | None = None) -> dict[str, float]:
        """Initial values of every joint, with ``overrides`` applied (unchecked)."""
        values = {j.name: j.initial for j in self.joints}
        for name, q in (overrides or {}).items():
            if name not in values:
                raise KeyError(f"joint_values names unknown joint {name!r}; joints are {sorted(values)}")
            values[name] = float(q)
        return values

    def link_frames(self, joint_values: Mapping[str, float] | None = None) -> dict[str, np.ndarray]:
        """World 4x4 frame of every link at the given joint values.

        Unnamed joints take their ``initial`` value; pass ``{}``-like
        overrides only for the joints you want to move.
        """
        values = self.joint_values(joint_values)
        by_child = {j.child: j for j in self.joints}
        frames: dict[str, np.ndarray] = {}

        def frame(link: str, depth: int = 0) -> np.ndarray:
            if link in frames:
                return frames[link]
            if depth > len(self.links) + 1:
                raise ValueError(f"joint cycle through link {link!r}")
            j = by_child.get(link)
            if j is None:
                f = np.eye(4)
            else:
                f = frame(j.parent, depth + 1) @ j.origin @ j.motion(values[j.name])
            frames[link] = f
            return f

        for link in self.links:
            frame(link.name)
        return frames

    def posed(self, joint_values: Mapping[str, float] | None) -> Scene:
        """A copy with every link moved to ``joint_values`` (others at initial)."""
        if not joint_values:
            return self
        moved = self.link_moves(joint_values)
        if not moved:
            return self
        parts = []
        for p in self.parts:
            delta = moved.get(p.link)
            if delta is None:
                parts.append(p)
                continue
            v = p.vertices @ delta[:3, :3].T + delta[:3, 3]
            prim = None if p.primitive is None else delta @ p.primitive
            parts.append(
                replace(
                    p,
                    vertices=v,
                    bounds=_moved_bounds(p, delta, v),
                    primitive=prim,
                    textures=tuple(t.moved(delta) for t in p.textures),
                )
            )
        initial = self.joint_values(joint_values)
        joints = tuple(replace(j, initial=initial[j.name]) for j in self.joints)
        return replace(self, parts=tuple(parts), joints=joints)

    def link_moves(self, joint_values: Mapping[str, float] | None) -> dict[str, np.ndarray]:
        """``{link: 4x4}`` world moves from the initial pose to ``joint_values``,
        for the links that move at all."""
        rest, now = self.link_frames(None), self.link_frames(joint_values)
        moves = {}
        for name in rest:
            delta = now[name] @ np.linalg.inv(rest[name])
            if np.abs(delta - np.eye(4)).max() > 1e-12:
                moves[name] = delta
        return moves

    # -- serialisation -------------------------------------------------
    def to_bytes(self) -> bytes:
        """Compact, pickle-free encoding (a zip of one JSON header + arrays)."""
        pictures: dict[int, int] = {}  # id(array) -> index: parts sharing a picture store it once
        shared: list[np.ndarray] = []
        for p in self.parts:
            for t in p.textures:
                if id(t.picture) not in pictures:
                    pictures[id(t.picture)] = len(shared)
                    shared.append(t.picture)
        header = {
            "format": "adsl-scene",
            "version": SCENE_FORMAT_VERSION,
            "label": self.label,
            "units": self.units,
            "labels": self.labels,
            "emptied": list(self.emptied),
            "pictures": [list(a.shape[:2]) for a in shared],
            "links": [[link.name, link.path, link.parent_joint] for link in self.links],
            "joints": [
                {
                    "name": j.name,
                    "joint_type": j.joint_type,
                    "parent": j.parent,
                    "child": j.child,
                    "origin": j.origin.tolist(),
                    "axis": j.axis.tolist(),
                    "limit": list(j.limit) if j.limit is not None else None,
                    "initial": j.initial,
                    "effort": j.effort,
                    "velocity": j.velocity,
                    "damping": j.damping,
                    "friction": j.friction,
                    "path": j.path,
                }
                for j in self.joints
            ],
            "parts": [
                {
                    "path": p.path,
                    "link": p.link,
                    "color": list(p.color),
                    "alpha": p.alpha,
                    "bounds": p.bounds.tolist(),
                    "kind": p.kind,
                    "label": p.label,
                    "deviation": p.deviation,
                    "density": p.density,
                    "primitive": None if p.primitive is None else p.primitive.tolist(),
                    "material": p.material,
                    **(
                        {
                            "textures": [
                                {
                                    "picture": pictures[id(t.picture)],
                                    "projection": t.projection,
                                    "frame": t.frame.tolist(),
                                    "decal": t.decal,
                                    "turns": t.turns,
                                    "material": t.material,
                                }
                                for t in p.textures
                            ]
                        }
                        if p.textures
                        else {}
                    ),
                }
                for p in self.parts
            ],
        }
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:

            def put(name: str, data: bytes | str) -> None:
                # A fixed timestamp: the same scene always encodes to the same bytes.
                z.writestr(zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0)), data, zipfile.ZIP_DEFLATED, 1)

            put("scene.json", json.dumps(header, allow_nan=True))
            for i, p in enumerate(self.parts):
                put(f"{i}.v", p.vertices.astype("<f8").tobytes())
                put(f"{i}.f", p.faces.astype("<i4" if len(p.vertices) < 2**31 else "<i8").tobytes())
            for k, a in enumerate(shared):
                put(f"picture{k}.rgba", np.ascontiguousarray(a, dtype=np.uint8).tobytes())
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes, *, max_parts: int | None = None, max_triangles: int | None = None) -> Scene:
        """Decode :meth:`to_bytes` output, checking every field (the bytes may
        come from an untrusted program); raises ``ValueError`` on anything else."""
        from adsl.scene_decode import decode_scene

        return decode_scene(
            data,
            (SCENE_FORMAT_VERSION, cls, Part, Link, JointSpec, Texture),
            max_parts=max_parts,
            max_triangles=max_triangles,
        )

    def save(self, path) -> str:
        """Write :meth:`to_bytes` atomically to ``path``; returns the path."""
        from adsl.atomic import atomic_write

        return str(atomic_write(path, self.to_bytes()))

    @classmethod
    def load(cls, path) -> Scene:
        with open(path, "rb") as fh:
            return cls.from_bytes(fh.read())

    # -- construction helpers (tests, importers) ------------------------
    @classmethod
    def from_meshes(
        cls,
        meshes: Mapping[str, object] | Iterable[tuple[str, object]],
        *,
        label: str = "Scene",
        colors: Mapping[str, Sequence[float]] | None = None,
    ) -> Scene:
        """A single-link scene from ``{path: trimesh-like}`` (anything with
        ``vertices`` and ``faces``). Meant for tests and imported meshes."""
        items = meshes.items() if isinstance(meshes, Mapping) else meshes
        parts = []
        for path, mesh in items:
            rgba = list((colors or {}).get(path, (0.8, 0.8, 0.8)))
            parts.append(
                Part(
                    path=path,
                    link=ROOT_LINK,
                    vertices=np.asarray(mesh.vertices),
                    faces=np.asarray(mesh.faces),
                    color=tuple(rgba[:3]),
                    alpha=rgba[3] if len(rgba) > 3 else 1.0,
                )
            )
        return cls(label=label, parts=tuple(parts))


def _moved_bounds(part: Part, delta: np.ndarray, moved_vertices: np.ndarray) -> np.ndarray:
    """Bounds after a rigid move: exact for pure translation, else from the mesh
    grown by the part's tessellation deviation."""
    if np.allclose(delta[:3, :3], np.eye(3), atol=1e-12):
        return part.bounds + delta[:3, 3]
    if not len(moved_vertices):
        return part.bounds
    lo = moved_vertices.min(axis=0) - part.deviation
    hi = moved_vertices.max(axis=0) + part.deviation
    return np.stack([lo, hi])


def _unknown_joint(name: str, names: list[str], func: str | None) -> str:
    if func:  # a DSL call: the closest names, then every one
        close = difflib.get_close_matches(name, names, n=3)
        hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
        listing = ", ".join(map(repr, names)) if names else "none (the asset has no joints)"
        return f"joint_values names unknown joint {name!r}{hint} joints are: {listing}"
    return (
        f"joint_values names unknown joint {name!r}; this asset's joints are {names or 'none'} "
        "(a nested one may be named by its last segment)"
    )


def _outside_limit(name: str, joint: JointSpec, q: float, func: str | None) -> str:
    """Why ``q`` is refused, with the unit, and the radians when ``q`` looks like degrees."""
    lo, hi = joint.limit
    if func:  # a DSL call
        unit = "m" if joint.joint_type == "prismatic" else "rad"
        return f"joint_values[{name!r}] = {q:g} {unit} is outside the joint's limit [{lo:g}, {hi:g}]"
    unit = "metres"
    if joint.joint_type != "prismatic":
        unit = "radians"
        if abs(q) > 2 * math.pi:  # beyond a full turn: most likely meant in degrees
            unit += f"; {q:g} degrees = {math.radians(q):.4g}"
    of = f" for joint {joint.name!r}" if name != joint.name else ""  # named by its last segment
    return (
        f"joint_values[{name!r}] = {q:g} is outside its limit [{lo:.4g}, {hi:.4g}] ({unit}){of}; "
        f"pass a value from {lo:.4g} to {hi:.4g}"
    )
