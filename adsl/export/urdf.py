"""URDF export: one link per rigid body, meshes and inertials included.

The bundle written for ``robot.urdf``::

    robot.urdf                      the robot description
    robot.joint_states.json         {"version": 1, "joints": {urdf joint: initial value}, ...}
    meshes/robot/<link>.obj/.mtl    visual mesh with part colours, in the link frame
    meshes/robot/<link>_hull_<i>.stl  convex collision pieces (binary STL), in the link frame
    meshes/robot/<link>.stl         the whole link as one collision mesh (``collision="mesh"`` only)

(the mesh folder is named after the URDF file, so several bundles can share
a directory).

Kinematics match the DSL exactly: a URDF joint's child frame is
``parent @ origin @ motion(q)`` with ``axis`` in the joint frame, which is the
DSL's ``JointSpec`` rule. Links joined by a ``fixed`` joint are merged into
their parent link (one URDF link per rigid body), with the fixed offset folded
into the outgoing joints' origins. The URDF's zero pose is the DSL's
construction pose; the sidecar JSON holds the ``initial`` values, and at any
joint values the URDF places each link where ``Scene.posed`` does.

Inertials come from each link's closed meshes: mass, centre of mass and the
inertia tensor about it, in the link frame. A part weighs its own density
(``set_density``) or else the export's ``density`` (kg/m^3); parts of one
density that interpenetrate are weighed as their union.
Everything is written in metres; ``units`` names the scene's unit.

Friction from the parts' materials goes into PyBullet's ``<contact>`` extension
(one value per link: the format's limit; the MJCF has one per geom). Each
moving joint's ``<dynamics>`` holds its damping and dry friction
(:mod:`adsl.export.dynamics`). Whether the root link is fixed to the world is
the loader's choice in URDF (PyBullet's ``useFixedBase``).
Collision geometry follows ``collision`` (:mod:`adsl.export.collision`):
``"auto"`` writes exact boxes, cylinders and spheres where the parts are
such, and convex pieces elsewhere; the sidecar JSON counts them.
"""

from __future__ import annotations

import json
import math
import numbers
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace

import numpy as np

from adsl.errors import ExportError
from adsl.export._frames import apply, fmt, rpy
from adsl.export._io import output_path, write_bundle
from adsl.export._prepare import scene_for_export, unit_scale
from adsl.export.collision import Geom, check_mode, geom_counts, incomplete_parts, part_geoms
from adsl.export.lint import lint_urdf
from adsl.export.mesh import Piece, concatenate_pieces, material_name, obj_and_mtl, stl_bytes
from adsl.mass import mass_properties
from adsl.materials import MATERIALS
from adsl.scene import DEFAULT_DENSITY, ROOT_LINK, Scene

__all__ = ["export_urdf", "to_urdf", "build_model", "model_for", "DEFAULT_EFFORT", "DEFAULT_VELOCITY"]

DEFAULT_EFFORT = 10.0  # N (prismatic) or N*m (revolute), when the DSL gives none
DEFAULT_VELOCITY = 1.0  # m/s or rad/s
MESH_DIR = "meshes"


def export_urdf(
    obj,
    path,
    *,
    density: float = DEFAULT_DENSITY,
    units: str | None = None,
    merge_fixed: bool = True,
    collision: str = "auto",
) -> str:
    """Write ``obj`` (Asset or Scene) as a URDF bundle at ``path`` (``.urdf``).

    ``density`` (kg/m^3, default water) weighs every part without a density
    of its own (``set_density``); ``units`` is the unit of the scene's
    coordinates (default: ``scene.units``, metres), one of ``m``, ``cm``,
    ``mm``, ``in``, ``ft``. ``merge_fixed=False`` keeps every
    DSL link as its own URDF link, joined by ``fixed`` joints. ``collision``
    is ``"auto"`` (exact primitives, else convex pieces), ``"convex"`` or
    ``"mesh"`` (one mesh per link). Returns the URDF path.
    """
    path = output_path(path, (".urdf",), "export_urdf")
    model = model_for(obj, "export_urdf", density, units, merge_fixed, collision)
    stem = os.path.splitext(os.path.basename(path))[0]
    paths = mesh_paths(model, stem)
    write_bundle(
        path,
        _bundle_files(model, stem, paths),
        check=lambda staging: lint_urdf(os.path.join(staging, stem + ".urdf"), meshes=link_mesh_arrays(model, paths)),
    )
    return path


def to_urdf(
    obj,
    *,
    name: str = "robot",
    density: float = DEFAULT_DENSITY,
    units: str | None = None,
    merge_fixed: bool = True,
    collision: str = "auto",
) -> str:
    """The URDF text :func:`export_urdf` would write as ``<name>.urdf``, without
    writing anything. Its mesh filenames (``meshes/<name>/<link>...``)
    are relative to where that URDF would be written, so they resolve only
    once :func:`export_urdf` has written the bundle there."""
    if not isinstance(name, str) or not name.strip():
        raise ExportError(f"to_urdf: name must be a non-empty file stem, got {name!r}")
    model = model_for(obj, "to_urdf", density, units, merge_fixed, collision)
    return urdf_xml(model, mesh_paths(model, name)).decode("utf-8")


def model_for(obj, func: str, density, units, merge_fixed: bool, collision: str = "auto") -> UrdfModel:
    """Check the exporters' common arguments and build the model."""
    check_mode(collision, func)
    scene = scene_for_export(obj, func)
    real = isinstance(density, numbers.Real) and not isinstance(density, bool)
    if not (real and math.isfinite(density) and density > 0):
        raise ExportError(f"{func}: density must be a positive number in kg/m^3, got {density!r}")
    scale = unit_scale(units if units is not None else scene.units, func)
    return build_model(scene, scale=scale, density=float(density), merge_fixed=merge_fixed, collision=collision)


def mesh_paths(model: UrdfModel, stem: str) -> dict[str, tuple[str, list[str | None]]]:
    """Link -> (visual mesh, one path or None per collision geom), relative to ``<stem>.urdf``."""
    folder = f"{MESH_DIR}/{sanitize(stem) or 'robot'}"
    out = {}
    for link in model.links:
        if not link.pieces:
            continue
        files: list[str | None] = []
        for i, g in enumerate(link.geoms):
            files.append(
                f"{folder}/{link.name}.stl"
                if g.kind == "mesh"
                else f"{folder}/{link.name}_hull_{i}.stl"
                if g.kind == "convex"
                else None
            )
        out[link.name] = (f"{folder}/{link.name}.obj", files)
    return out


# -- model ---------------------------------------------------------------
@dataclass
class UrdfLink:
    name: str
    pieces: list[Piece] = field(default_factory=list)  # link frame, metres
    densities: list[float] = field(default_factory=list)  # kg/m^3, one per piece
    mass: float = 0.0
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    geoms: list[Geom] = field(default_factory=list)  # collision, link frame, metres


@dataclass
class UrdfJoint:
    name: str
    dsl_name: str
    joint_type: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4), metres
    axis: np.ndarray
    limit: tuple[float, float] | None
    effort: float
    velocity: float
    initial: float
    damping: float | None = None  # the DSL's, SI; None: adsl.export.dynamics's default
    friction: float | None = None


@dataclass
class UrdfModel:
    name: str
    links: list[UrdfLink]
    joints: list[UrdfJoint]
    link_names: dict[str, str]  # DSL link -> URDF link it was merged into
    link_frames: dict[str, str]  # URDF link -> DSL link whose frame it uses
    default_density_parts: list[str] = field(default_factory=list)  # parts weighed at the export's density

    @property
    def collision_counts(self) -> dict[str, int]:
        return geom_counts(g for link in self.links for g in link.geoms)

    @property
    def collision_incomplete(self) -> list[str]:
        """Parts whose convex decomposition timed out: each collides as its one hull."""
        return incomplete_parts(g for link in self.links for g in link.geoms)

    @property
    def mass(self) -> float:
        return sum(link.mass for link in self.links if link.pieces)


def sanitize(name: str) -> str:
    """A URDF/ROS-friendly name: letters, digits, ``_`` and ``-`` only."""
    return re.sub(r"[^A-Za-z0-9_-]", "_", name).strip("_")


MAX_NAME = 120  # characters of a link or joint name: <link>_hull_<i>.stl stays far below 255 bytes


class _Names:
    def __init__(self):
        self.used: set[str] = set()

    def take(self, raw: str, fallback: str) -> str:
        base = (sanitize(raw) or fallback)[:MAX_NAME]
        name, i = base, 1
        while name in self.used:
            name, i = f"{base}_{i}", i + 1
        self.used.add(name)
        return name


def build_model(
    scene: Scene,
    *,
    scale: float = 1.0,
    density: float = DEFAULT_DENSITY,
    merge_fixed: bool = True,
    collision: str = "auto",
) -> UrdfModel:
    """The URDF structure of ``scene`` (no files written)."""
    joint_of = _parent_joints(scene)
    frames = scene.link_frames()
    body: dict[str, str] = {}

    def body_of(link: str) -> str:
        if link not in body:
            j = joint_of.get(link)
            merged = merge_fixed and j is not None and j.joint_type == "fixed"
            body[link] = body_of(j.parent) if merged else link
        return body[link]

    for link in scene.links:
        body_of(link.name)
    link_names, joint_names = _Names(), _Names()
    urdf_name = {}
    for link in scene.links:
        if body[link.name] == link.name:
            if link.name == ROOT_LINK:
                urdf_name[link.name] = link_names.take(scene.label, "base_link")
            else:
                urdf_name[link.name] = link_names.take(link.name, "link")
    links = {name: UrdfLink(urdf_name[name]) for name in urdf_name}
    for part in scene.parts:
        owner = body[part.link]
        to_link = np.linalg.inv(frames[owner])
        local = apply(to_link, part.vertices) * scale
        into_link = np.diag([scale, scale, scale, 1.0]) @ to_link  # the pictures ride along
        links[owner].pieces.append(
            Piece(
                part.path, local, part.faces, part.color, part.alpha, tuple(t.moved(into_link) for t in part.textures)
            )
        )
        links[owner].densities.append(density if part.density is None else part.density)
        if collision != "mesh":
            unit = None
            if part.primitive is not None:
                unit = np.diag([scale, scale, scale, 1.0]) @ to_link @ part.primitive
            geoms = part_geoms(part.path, part.kind, unit, local, part.faces, collision)
            if part.material is not None:
                geoms = [replace(g, friction=MATERIALS[part.material].friction) for g in geoms]
            links[owner].geoms += geoms
    for link in links.values():
        _mass_properties(link)
        if collision == "mesh" and link.pieces:
            v, f = concatenate_pieces(link.pieces)
            link.geoms = [Geom("mesh", link.name, np.eye(4), (), v, f)]
    joints = []
    for j in scene.joints:
        if body[j.child] != j.child:
            continue  # merged into its parent's link
        parent = body[j.parent]
        # Fold the fixed chain between the parent body and the joint's parent link.
        origin = np.linalg.inv(frames[parent]) @ frames[j.parent] @ j.origin
        origin[:3, 3] *= scale
        norm = np.linalg.norm(j.axis_local)
        axis = j.axis_local / norm if norm > 0 else np.array([0.0, 0.0, 1.0])
        kind = j.joint_type
        limit = j.limit
        if kind == "revolute" and limit is None:
            kind = "continuous"
        if kind in ("continuous", "fixed"):
            limit = None
        if kind == "prismatic":
            if limit is None:
                raise ExportError(
                    f"export_urdf: prismatic joint {j.name!r} has no limit; URDF needs one, "
                    "give it limit=(lower, upper)"
                )
            limit = (limit[0] * scale, limit[1] * scale)
        initial = j.initial * scale if kind == "prismatic" else j.initial
        joints.append(
            UrdfJoint(
                name=joint_names.take(j.name, "joint"),
                dsl_name=j.name,
                joint_type=kind,
                parent=urdf_name[parent],
                child=urdf_name[j.child],
                origin=origin,
                axis=axis,
                limit=limit,
                effort=_rate(j.effort, DEFAULT_EFFORT, "effort", j.name),
                velocity=_rate(j.velocity, DEFAULT_VELOCITY, "velocity", j.name),
                initial=initial,
                damping=_rate(j.damping, None, "damping", j.name),
                friction=_rate(j.friction, None, "friction", j.name),
            )
        )
    return UrdfModel(
        name=sanitize(scene.label) or "robot",
        links=[links[name] for name in urdf_name],
        joints=joints,
        link_names={link: urdf_name[body[link]] for link in body},
        link_frames={urdf: dsl for dsl, urdf in urdf_name.items()},
        default_density_parts=[p.path for p in scene.parts if p.density is None],
    )


def _parent_joints(scene: Scene) -> dict:
    joint_of = {}
    for j in scene.joints:
        if j.child in joint_of:
            raise ExportError(
                f"export_urdf: link {j.child!r} is the child of two joints "
                f"({joint_of[j.child].name!r} and {j.name!r}); a URDF must be a tree"
            )
        joint_of[j.child] = j
    for link in scene.links:
        if link.name != ROOT_LINK and link.name not in joint_of:
            raise ExportError(f"export_urdf: link {link.name!r} is not attached to the tree by any joint")
    if ROOT_LINK in joint_of:
        raise ExportError(f"export_urdf: the root link {ROOT_LINK!r} cannot be a joint child")
    return joint_of


def _rate(value, default: float | None, name: str, joint: str) -> float | None:
    if value is None:
        return default
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise ExportError(
            f"export_urdf: joint {joint!r} has {name} {value}; URDF needs a finite value >= 0 "
            "(or leave it unset for the default)"
        )
    return value


def _mass_properties(link: UrdfLink) -> None:
    if not link.pieces:
        # A frame without geometry: a tiny mass keeps physics engines happy.
        link.mass, link.inertia = 1e-6, np.eye(3) * 1e-9
        return
    from adsl.csg import union_mesh

    by_density: dict[float, list[Piece]] = {}
    for piece, density in zip(link.pieces, link.densities, strict=True):
        by_density.setdefault(density, []).append(piece)
    bodies = []  # (mass, centre, inertia about that centre), one per density
    for density, pieces in by_density.items():
        meshes = [(p.vertices, p.faces) for p in pieces]
        # Parts that interpenetrate (a knob sunk into a door) would count the shared
        # volume twice; weigh their union instead. Disjoint or touching parts add up
        # exactly. Only parts of one density are united: where a steel part sinks
        # into a wooden one, neither density owns the shared volume, so each part
        # keeps its whole volume (the sum over parts) rather than guessing.
        merged = union_mesh(meshes) if _any_overlap([p.vertices for p in pieces]) else None
        if merged is not None:
            meshes = [merged]
        props = mass_properties(np.concatenate([v[f] for v, f in meshes]), density=density)
        if not props.volume > 0:
            raise ExportError(
                f"export_urdf: link {link.name!r} has non-positive volume {props.volume:.3g} "
                "(inside-out or flat parts); it cannot get a mass"
            )
        bodies.append((props.mass, props.center, props.inertia))
    if len(bodies) == 1:
        link.mass, link.center, link.inertia = bodies[0]
        return
    link.mass = sum(m for m, _, _ in bodies)
    link.center = sum(m * c for m, c, _ in bodies) / link.mass
    # Each inertia is about that body's own centre of mass: move each
    # to the link's centre (parallel-axis theorem) before adding them up.
    link.inertia = np.zeros((3, 3))
    for m, c, inertia in bodies:
        r = c - link.center
        link.inertia += inertia + m * (np.dot(r, r) * np.eye(3) - np.outer(r, r))


def _any_overlap(pieces: list[np.ndarray]) -> bool:
    """Whether any two pieces' boxes overlap with positive volume (touching is not overlap)."""
    if len(pieces) < 2:
        return False
    lo = np.array([v.min(axis=0) for v in pieces])
    hi = np.array([v.max(axis=0) for v in pieces])
    eps = 1e-9 * max(float(np.ptp(np.concatenate([lo, hi]), axis=0).max()), 1e-12)
    for start in range(0, len(pieces), 256):  # rows in blocks: memory stays O(256 n)
        a_lo, a_hi = lo[start : start + 256, None, :], hi[start : start + 256, None, :]
        both = ((a_lo < hi[None] - eps) & (lo[None] < a_hi - eps)).all(axis=2)
        rows = np.arange(both.shape[0])
        both[rows, rows + start] = False  # a piece against itself
        if both.any():
            return True
    return False


# -- files ---------------------------------------------------------------
def _link_meshes(model: UrdfModel, paths: dict[str, tuple[str, list[str | None]]]):
    """``(relative path, link, pieces, is_visual)`` for every mesh file of every
    link: its visual OBJ first, then its collision STLs."""
    for link in model.links:
        if link.name not in paths:
            continue
        visual, collision = paths[link.name]
        yield visual, link, link.pieces, True
        for geom, rel in zip(link.geoms, collision, strict=True):
            if rel is not None:
                yield rel, link, [Piece(geom.part, geom.vertices, geom.faces, (1, 1, 1), 1.0)], False


def link_mesh_arrays(model: UrdfModel, paths: dict[str, tuple[str, list[str | None]]]) -> dict[str, tuple]:
    """``{relative path: (vertices, faces)}`` of the meshes :func:`link_mesh_files` writes, for the lint."""
    return {rel: concatenate_pieces(pieces) for rel, _, pieces, _ in _link_meshes(model, paths)}


def link_mesh_files(model: UrdfModel, paths: dict[str, tuple[str, list[str | None]]]) -> dict[str, bytes]:
    """``{relative path: bytes}`` of every link's visual OBJ+MTL and collision STLs (URDF and MJCF share them)."""
    files: dict[str, bytes] = {}
    for rel, link, pieces, is_visual in _link_meshes(model, paths):
        if is_visual:
            obj, mtl = obj_and_mtl(pieces, f"{link.name}.mtl", link.name)
            files[rel[: -len(".obj")] + ".mtl"] = mtl
            files[rel] = obj
        else:
            files[rel] = stl_bytes(pieces, link.name)
    return files


def _bundle_files(model: UrdfModel, stem: str, mesh_files) -> dict[str, bytes]:
    files = link_mesh_files(model, mesh_files)
    files[stem + ".joint_states.json"] = sidecar_json(model)
    files[stem + ".urdf"] = urdf_xml(model, mesh_files)  # last: it appears only once its meshes are in place
    return files


def sidecar_json(model: UrdfModel) -> bytes:
    """The ``<stem>.joint_states.json`` beside a URDF or MJCF: initial joint
    values, DSL -> file names, collision geom counts and total mass."""
    return json.dumps(
        {
            "version": 1,
            "joints": {j.name: j.initial for j in model.joints if j.joint_type != "fixed"},
            "dsl_joint_names": {j.name: j.dsl_name for j in model.joints},
            "links": model.link_names,
            "link_frames": model.link_frames,
            "collision": model.collision_counts,
            "collision_incomplete": model.collision_incomplete,
            "mass_kg": round(model.mass, 6),
            "default_density_parts": model.default_density_parts,
        },
        indent=2,
    ).encode("utf-8")


def urdf_xml(model: UrdfModel, mesh_files: dict[str, tuple[str, list[str | None]]]) -> bytes:
    """The URDF document for ``model``; ``mesh_files`` is :func:`mesh_paths`."""
    from adsl.export.dynamics import joint_dynamics

    dynamics = joint_dynamics(model)
    robot = ET.Element("robot", name=model.name)
    for link in model.links:
        el = ET.SubElement(robot, "link", name=link.name)
        inertial = ET.SubElement(el, "inertial")
        ET.SubElement(inertial, "origin", xyz=fmt(*link.center), rpy="0 0 0")
        ET.SubElement(inertial, "mass", value=fmt(link.mass))
        i = link.inertia
        ET.SubElement(
            inertial,
            "inertia",
            ixx=fmt(i[0, 0]),
            ixy=fmt(i[0, 1]),
            ixz=fmt(i[0, 2]),
            iyy=fmt(i[1, 1]),
            iyz=fmt(i[1, 2]),
            izz=fmt(i[2, 2]),
        )
        if link.name in mesh_files:
            visual_file, collision_file = mesh_files[link.name]
            visual = ET.SubElement(el, "visual", name=f"{link.name}_visual")
            ET.SubElement(visual, "origin", xyz="0 0 0", rpy="0 0 0")
            ET.SubElement(ET.SubElement(visual, "geometry"), "mesh", filename=visual_file)
            color, alpha = dominant_color(link.pieces)
            material = ET.SubElement(visual, "material", name=material_name(color, alpha))
            ET.SubElement(material, "color", rgba=fmt(*color, alpha))
            for i, (geom, rel) in enumerate(zip(link.geoms, collision_file, strict=True)):
                _collision_xml(el, f"{link.name}_collision_{i}", geom, rel)
            friction = [g.friction for g in link.geoms if g.friction is not None]
            if friction:  # PyBullet's extension (one value per link): the most common among the geoms
                contact = ET.SubElement(el, "contact")
                ET.SubElement(contact, "lateral_friction", value=fmt(max(set(friction), key=friction.count)))
    for j in model.joints:
        el = ET.SubElement(robot, "joint", name=j.name, type=j.joint_type)
        ET.SubElement(el, "origin", xyz=fmt(*j.origin[:3, 3]), rpy=fmt(*rpy(j.origin[:3, :3])))
        ET.SubElement(el, "parent", link=j.parent)
        ET.SubElement(el, "child", link=j.child)
        if j.joint_type == "fixed":
            continue
        ET.SubElement(el, "axis", xyz=fmt(*j.axis))
        limit = {"effort": fmt(j.effort), "velocity": fmt(j.velocity)}
        if j.limit is not None:
            limit = {"lower": fmt(j.limit[0]), "upper": fmt(j.limit[1]), **limit}
        ET.SubElement(el, "limit", **limit)
        ET.SubElement(el, "dynamics", damping=fmt(dynamics[j.name].damping), friction=fmt(dynamics[j.name].friction))
    ET.indent(robot)
    return b'<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="utf-8") + b"\n"


def _collision_xml(link_el, name: str, geom: Geom, rel: str | None) -> None:
    el = ET.SubElement(link_el, "collision", name=name)
    ET.SubElement(el, "origin", xyz=fmt(*geom.pose[:3, 3]), rpy=fmt(*rpy(geom.pose[:3, :3])))
    shape = ET.SubElement(el, "geometry")
    if geom.kind == "box":
        ET.SubElement(shape, "box", size=fmt(*geom.size))
    elif geom.kind == "cylinder":
        ET.SubElement(shape, "cylinder", radius=fmt(geom.size[0]), length=fmt(geom.size[1]))
    elif geom.kind == "sphere":
        ET.SubElement(shape, "sphere", radius=fmt(geom.size[0]))
    else:
        ET.SubElement(shape, "mesh", filename=rel)


def dominant_color(pieces: list[Piece]) -> tuple[tuple[float, ...], float]:
    """The colour covering the largest surface area of a link (URDF allows one)."""
    area: dict[tuple, float] = {}
    for p in pieces:
        tri = p.vertices[p.faces]
        a = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
        key = (tuple(p.color), p.alpha)
        area[key] = area.get(key, 0.0) + float(a)
    return max(area, key=area.get)
