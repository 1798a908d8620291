"""MJCF export: the URDF model as a MuJoCo scene description.

The bundle written for ``robot.xml``::

    robot.xml                       the MJCF model
    meshes/robot/<link>.obj         visual mesh per link (group 2, no contacts), shared with the URDF
    meshes/robot/<link>_visual_<k>.obj  a link of several colours: one mesh per colour
    meshes/robot/<link>_hull_<i>.stl  convex collision pieces

It is built from the same :func:`~adsl.export.urdf.build_model` as the URDF:
the same bodies, joint frames, masses, inertias and collision geoms, so both
files place every link alike at the same joint values. Joints get limits,
physical damping and dry friction (``frictionloss``), and with
``actuators=True`` a position servo each (``kp``, ``kv``, ``forcerange`` from
the joint's effort): see :mod:`adsl.export.dynamics`. ``actuators=False``
writes passive joints. MuJoCo has no joint velocity limit; the joint's
``velocity`` is kept in the URDF's ``<limit>`` only.

Contacts are those of a hand-written MJCF: a ``<contact><exclude>`` per
joint drops contacts between each body and its parent (a drawer slides on
the carcass it hangs from; MuJoCo's own parent filter skips a root welded to
the world), and every other pair collides. ``base`` chooses the root:
``"fixed"`` to the world, ``"free"`` (a free joint, as for an object put on a
table), or ``"auto"``: free when the asset stands on wheels (a continuous,
horizontal joint whose link reaches the asset's lowest point), else fixed.
Each collision geom carries its part's friction. A keyframe ``initial``
holds the DSL's initial joint values.

Contacts are stiff: the collision geoms have ``solref`` :data:`CONTACT_TIME`
(0.004 s, twice the timestep, the stiffest MuJoCo keeps stable; its default
0.02 s lets a light object falling at 2.5 m/s sink 18 mm, through a 4 mm
bowl floor or a 12 mm drawer bottom) and ``priority="1"``, so a contact
with anything added to the model (a ball, a gripper's finger) uses them
rather than the average with the other geom's default.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET

import numpy as np

from adsl.errors import ExportError
from adsl.export._frames import apply, fmt, quaternion_xyzw
from adsl.export._io import output_path, write_bundle
from adsl.export.collision import Geom
from adsl.export.dynamics import SERVO_HZ, joint_dynamics, zero_frames
from adsl.export.mesh import Piece, material_name, obj_and_mtl
from adsl.export.urdf import UrdfModel, link_mesh_files, mesh_paths, model_for, sidecar_json
from adsl.pictures import png_bytes
from adsl.scene import DEFAULT_DENSITY
from adsl.textures import picture_over, textured_pieces

__all__ = ["BASES", "SERVO_HZ", "export_mjcf", "root_is_free", "to_mjcf"]

BASES = ("auto", "fixed", "free")
TIMESTEP = 0.002
CONTACT_TIME = 2 * TIMESTEP  # s: the collision geoms' solref time constant (see the module doc)
DEFAULT_FRICTION = (1.0, 0.005, 0.0001)  # MuJoCo's own defaults: sliding, torsional, rolling
_JOINT_TYPES = {"revolute": "hinge", "continuous": "hinge", "prismatic": "slide"}


def export_mjcf(
    obj,
    path,
    *,
    density: float = DEFAULT_DENSITY,
    units: str | None = None,
    collision: str = "auto",
    actuators: bool = True,
    base: str = "auto",
) -> str:
    """Write ``obj`` (Asset or Scene) as an MJCF bundle at ``path`` (``.xml``).

    ``density``, ``units`` and ``collision`` mean what they do for
    :func:`~adsl.export.urdf.export_urdf`. ``actuators`` adds a position
    actuator per moving joint (``False``: passive joints); ``base`` is
    ``"auto"``, ``"fixed"`` (root welded to the world) or ``"free"`` (a free
    joint). Returns the MJCF path.
    """
    path = output_path(path, (".xml",), "export_mjcf")
    _check_base(base, "export_mjcf")
    model = model_for(obj, "export_mjcf", density, units, True, collision)
    stem = os.path.splitext(os.path.basename(path))[0]
    write_bundle(path, mjcf_files(model, stem, actuators=actuators, base=base))
    return path


def to_mjcf(
    obj,
    *,
    name: str = "robot",
    density: float = DEFAULT_DENSITY,
    units: str | None = None,
    collision: str = "auto",
    actuators: bool = True,
    base: str = "auto",
) -> str:
    """The MJCF text :func:`export_mjcf` would write as ``<name>.xml`` (its mesh
    files resolve only once the bundle is written)."""
    if not isinstance(name, str) or not name.strip():
        raise ExportError(f"to_mjcf: name must be a non-empty file stem, got {name!r}")
    _check_base(base, "to_mjcf")
    model = model_for(obj, "to_mjcf", density, units, True, collision)
    return mjcf_xml(model, mesh_paths(model, name), actuators=actuators, base=base).decode("utf-8")


def _check_base(base, func: str) -> None:
    if base not in BASES:
        raise ExportError(f"{func}: base must be one of {', '.join(map(repr, BASES))}, got {base!r}")


def visual_meshes(link, paths):
    """``[(mesh name, file, colour, alpha, pieces, picture)]`` of a link's visual geoms:
    one per colour, since an MJCF geom has one material (``pieces`` None: the link's
    shared OBJ), then one per picture on its parts (``picture``: ``(texture, corners,
    uv)``, an OBJ with texture coordinates and a PNG beside it; else None)."""
    visual = paths[link.name][0]
    stem = visual[: -len(".obj")]
    plain: list = []
    pictures: list = []
    for piece in link.pieces:
        if not piece.textures:
            plain.append(piece)
            continue
        (corners, _), textured = textured_pieces(piece.vertices, piece.faces, piece.textures)
        if len(corners):
            plain.append(
                Piece(
                    piece.name,
                    corners.reshape(-1, 3),
                    np.arange(3 * len(corners)).reshape(-1, 3),
                    piece.color,
                    piece.alpha,
                )
            )
        pictures += [(piece, texture, c, uv) for texture, c, _, uv in textured]
    groups: dict[tuple, list] = {}
    for piece in plain:
        groups.setdefault((tuple(piece.color), piece.alpha), []).append(piece)
    if len(groups) == 1 and not any(p.textures for p in link.pieces):
        ((color, alpha),) = groups
        return [(f"{link.name}_visual", visual, color, alpha, None, None)]
    out = [
        (f"{link.name}_visual_{k}", f"{stem}_visual_{k}.obj", color, alpha, pieces, None)
        for k, ((color, alpha), pieces) in enumerate(groups.items())
    ]
    out += [
        (f"{link.name}_picture_{k}", f"{stem}_picture_{k}.obj", piece.color, piece.alpha, None, (texture, c, uv))
        for k, (piece, texture, c, uv) in enumerate(pictures)
    ]
    return out


def _picture_obj(corners: np.ndarray, uv: np.ndarray, title: str) -> bytes:
    """An OBJ of (k, 3, 3) corners with texture coordinates (OBJ's v = 0 is the
    picture's bottom row; MuJoCo flips it to its own image convention on loading)."""
    v = corners.reshape(-1, 3)
    t = uv.reshape(-1, 2)
    idx = np.arange(1, len(v) + 1).reshape(-1, 3)
    text = (
        f"# {' '.join(title.split())}: a picture, written by adsl-mcp\n"
        + "v %.9g %.9g %.9g\n" * len(v) % tuple(v.ravel().tolist())
        + "vt %.9g %.9g\n" * len(t) % tuple(t.ravel().tolist())
        + "f %d/%d %d/%d %d/%d\n" * len(idx) % tuple(np.repeat(idx, 2, axis=1).ravel().tolist())
    )
    return text.encode("utf-8")


def _picture_name(mesh_name: str) -> str:
    return f"{mesh_name}_texture"


def mjcf_files(model: UrdfModel, stem: str, *, actuators: bool = True, base: str = "auto") -> dict[str, bytes]:
    """``{relative path: bytes}`` of the bundle; the MJCF last (it names the others)."""
    paths = mesh_paths(model, stem)
    files = link_mesh_files(model, paths)
    for link in model.links:
        if link.name in paths:
            for name, rel, color, _, pieces, picture in visual_meshes(link, paths):
                if pieces is not None:
                    mtl = rel.rsplit("/", 1)[-1][: -len(".obj")] + ".mtl"
                    files[rel], files[rel[: -len(".obj")] + ".mtl"] = obj_and_mtl(pieces, mtl, name)
                if picture is not None:
                    texture, corners, uv = picture
                    files[rel] = _picture_obj(corners, uv, name)
                    files[rel[: -len(".obj")] + ".png"] = png_bytes(picture_over(texture, color))
    files[stem + ".joint_states.json"] = sidecar_json(model)
    files[stem + ".xml"] = mjcf_xml(model, paths, actuators=actuators, base=base)
    return files


def root_is_free(model: UrdfModel, base: str = "auto") -> bool:
    """Whether ``base`` gives the root body a free joint (see the module doc for ``"auto"``)."""
    if base != "auto":
        return base == "free"
    frames = zero_frames(model)
    lowest = {
        link.name: min(
            (float((apply(frames[link.name], p.vertices))[:, 2].min()) for p in link.pieces), default=math.inf
        )
        for link in model.links
    }
    floor = min(lowest.values())
    below: dict[str, list[str]] = {}
    for j in model.joints:
        below.setdefault(j.parent, []).append(j.child)

    def reach(name: str) -> float:
        return min([lowest[name], *(reach(c) for c in below.get(name, []))])

    for j in model.joints:
        axis = frames[j.child][:3, :3] @ j.axis
        if j.joint_type == "continuous" and abs(axis[2]) < 0.1 and reach(j.child) < floor + 1e-3:
            return True
    return False


def mjcf_xml(model: UrdfModel, paths, *, actuators: bool = True, base: str = "auto") -> bytes:
    """The MJCF document for ``model``; ``paths`` is :func:`~adsl.export.urdf.mesh_paths`."""
    free_base = root_is_free(model, base)
    root = ET.Element("mujoco", model=model.name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true", meshdir=".")
    ET.SubElement(root, "option", timestep=fmt(TIMESTEP), integrator="implicitfast")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", friction=fmt(*DEFAULT_FRICTION))
    visual_class = ET.SubElement(default, "default", {"class": "visual"})
    ET.SubElement(visual_class, "geom", contype="0", conaffinity="0", group="2", density="0")
    collision_class = ET.SubElement(default, "default", {"class": "collision"})
    ET.SubElement(collision_class, "geom", group="3", rgba="0.5 0.6 0.7 1", solref=fmt(CONTACT_TIME, 1.0), priority="1")
    asset = ET.SubElement(root, "asset")
    for link in model.links:
        if link.name not in paths:
            continue
        _, collision = paths[link.name]
        for name, rel, color, alpha, _, picture in visual_meshes(link, paths):
            if picture is not None:  # a flat decal has no volume (the link's mass comes from its parts)
                ET.SubElement(asset, "mesh", name=name, file=rel, inertia="shell")
                ET.SubElement(asset, "texture", name=_picture_name(name), type="2d", file=rel[: -len(".obj")] + ".png")
                ET.SubElement(
                    asset,
                    "material",
                    name=_picture_name(name),
                    texture=_picture_name(name),
                    rgba=fmt(1.0, 1.0, 1.0, alpha),
                )
                continue
            # a part's rest around its pictures is an open mesh: only its area is sure to be positive
            shell = {"inertia": "shell"} if any(p.textures for p in link.pieces) else {}
            ET.SubElement(asset, "mesh", name=name, file=rel, **shell)
            if asset.find(f"material[@name='{material_name(color, alpha)}']") is None:
                ET.SubElement(asset, "material", name=material_name(color, alpha), rgba=fmt(*color, alpha))
        for i, rel in enumerate(collision):
            if rel is not None:
                ET.SubElement(asset, "mesh", name=f"{link.name}_hull_{i}", file=rel)
    world = ET.SubElement(root, "worldbody")
    children: dict[str, list] = {}
    for j in model.joints:
        children.setdefault(j.parent, []).append(j)
    links = {link.name: link for link in model.links}
    dynamics = joint_dynamics(model)
    root_link = model.links[0]
    base_el = _body(world, root_link, np.eye(4), paths)
    if free_base:
        ET.SubElement(base_el, "freejoint", name=f"{root_link.name}_free")

    def grow(parent_el, link_name: str) -> None:
        for j in children.get(link_name, []):
            el = _body(parent_el, links[j.child], j.origin, paths)
            if j.joint_type != "fixed":
                dyn = dynamics[j.name]
                attrs = {
                    "name": j.name,
                    "type": _JOINT_TYPES[j.joint_type],
                    "axis": fmt(*j.axis),
                    "damping": fmt(dyn.damping),
                    "frictionloss": fmt(dyn.friction),
                }
                if j.limit is not None:
                    attrs["range"] = fmt(*j.limit)
                ET.SubElement(el, "joint", attrs)
            grow(el, j.child)

    grow(base_el, root_link.name)
    if model.joints:  # each body's contacts with its parent: the joint guides it there
        contact = ET.SubElement(root, "contact")
        for j in model.joints:
            ET.SubElement(contact, "exclude", body1=j.parent, body2=j.child)
    moving = [j for j in model.joints if j.joint_type != "fixed"]
    if actuators and moving:
        act = ET.SubElement(root, "actuator")
        for j in moving:
            dyn = dynamics[j.name]
            attrs = {
                "name": j.name,
                "joint": j.name,
                "kp": fmt(dyn.kp),
                "kv": fmt(dyn.kv),
                "forcerange": fmt(-j.effort, j.effort),
            }
            if j.limit is not None:
                attrs["ctrlrange"] = fmt(*j.limit)
            ET.SubElement(act, "position", attrs)
    if moving:
        qpos = ([0.0] * 7 if free_base else []) + [j.initial for j in moving]
        if free_base:
            qpos[3] = 1.0  # identity quaternion w
        key = ET.SubElement(ET.SubElement(root, "keyframe"), "key", name="initial", qpos=fmt(*qpos))
        if actuators:
            key.set("ctrl", fmt(*[j.initial for j in moving]))
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8") + b"\n"


def _body(parent_el, link, pose: np.ndarray, paths) -> ET.Element:
    x, y, z, w = quaternion_xyzw(pose[:3, :3])
    el = ET.SubElement(parent_el, "body", name=link.name, pos=fmt(*pose[:3, 3]), quat=fmt(w, x, y, z))
    i = link.inertia
    ET.SubElement(
        el,
        "inertial",
        pos=fmt(*link.center),
        mass=fmt(link.mass),
        fullinertia=fmt(i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]),
    )
    if link.name not in paths:
        return el
    for name, _, color, alpha, _, picture in visual_meshes(link, paths):
        ET.SubElement(
            el,
            "geom",
            {
                "class": "visual",
                "type": "mesh",
                "mesh": name,
                "material": _picture_name(name) if picture else material_name(color, alpha),
            },
        )
    for i, geom in enumerate(link.geoms):
        ET.SubElement(el, "geom", _geom_attrs(geom, f"{link.name}_hull_{i}", f"{link.name}_collision_{i}"))
    return el


def _geom_attrs(geom: Geom, mesh: str, name: str) -> dict[str, str]:
    attrs = {"name": name, "class": "collision"}
    if geom.friction is not None:
        attrs["friction"] = fmt(geom.friction, *DEFAULT_FRICTION[1:])
    if geom.kind in ("convex", "mesh"):
        return {**attrs, "type": "mesh", "mesh": mesh}
    x, y, z, w = quaternion_xyzw(geom.pose[:3, :3])
    attrs.update(pos=fmt(*geom.pose[:3, 3]), quat=fmt(w, x, y, z))
    if geom.kind == "box":
        return {**attrs, "type": "box", "size": fmt(*(0.5 * np.asarray(geom.size)))}
    if geom.kind == "cylinder":
        return {**attrs, "type": "cylinder", "size": fmt(geom.size[0], 0.5 * geom.size[1])}
    return {**attrs, "type": "sphere", "size": fmt(geom.size[0])}
