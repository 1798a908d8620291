"""Turn the exporters' input into a Scene that is safe to write.

Exporters accept an ``Asset`` or a :class:`~adsl.scene.Scene`. Anything that
would produce a broken file (no geometry, an empty boolean result, NaN
coordinates, a joint that is not a rigid motion) is refused here with a
``ValueError`` that names the offending part or joint and says how to fix it.
"""

from __future__ import annotations

import numpy as np

from adsl.errors import ExportError
from adsl.scene import Scene

__all__ = ["scene_for_export", "unit_scale", "UNIT_SCALE"]

RIGID_TOL = 1e-6
# Metres per scene unit (URDF and glTF are both in metres).
UNIT_SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}


def unit_scale(units: str, what: str) -> float:
    """Metres per ``units``; a clear error for an unknown unit."""
    if units not in UNIT_SCALE:
        raise ExportError(f"{what}: units {units!r} is not one of {sorted(UNIT_SCALE)}")
    return UNIT_SCALE[units]


def scene_for_export(obj, what: str) -> Scene:
    """Evaluate ``obj`` if needed and check it can be exported.

    ``what`` names the calling exporter in error messages (``"export_glb"``).
    """
    if isinstance(obj, Scene):
        scene = obj
    else:
        from adsl.evaluate import as_scene

        scene = as_scene(obj)
    if scene.emptied:
        raise ExportError(
            f"{what}: part {scene.emptied[0]!r} is an empty boolean result (a difference that removed "
            "everything or an intersection of disjoint shapes)"
            + (f", and so are {list(scene.emptied[1:])}" if len(scene.emptied) > 1 else "")
            + "; fix or remove it before exporting"
        )
    if not scene.parts or scene.is_empty:
        raise ExportError(
            f"{what}: asset {scene.label!r} has no geometry; attach at least one part (e.g. Cube(...)) before exporting"
        )
    for part in scene.parts:
        _check_part(part, what)
    links = {link.name for link in scene.links}
    for part in scene.parts:
        if part.link not in links:
            raise ExportError(
                f"{what}: part {part.path!r} belongs to unknown link {part.link!r}; links are {sorted(links)}"
            )
    for joint in scene.joints:
        _check_joint(joint, links, what)
    return scene


def _check_part(part, what: str) -> None:
    if not len(part.faces):
        raise ExportError(
            f"{what}: part {part.path!r} has no triangles (an empty boolean result, e.g. a "
            "difference that removed everything or an intersection of disjoint shapes); "
            "fix or remove that part"
        )
    if not np.isfinite(part.vertices).all():
        raise ExportError(
            f"{what}: part {part.path!r} has non-finite (NaN or infinite) vertex coordinates; "
            "check the sizes and offsets used to build it"
        )
    if part.faces.min() < 0 or part.faces.max() >= len(part.vertices):
        raise ExportError(f"{what}: part {part.path!r} has face indices outside 0..{len(part.vertices) - 1}")
    rgba = (*part.color, part.alpha)
    if not all(np.isfinite(c) and 0.0 <= c <= 1.0 for c in rgba):
        raise ExportError(f"{what}: part {part.path!r} has colour/alpha {rgba}; each channel must be in [0, 1]")


def _check_joint(joint, links: set[str], what: str) -> None:
    for end in (joint.parent, joint.child):
        if end not in links:
            raise ExportError(f"{what}: joint {joint.name!r} connects unknown link {end!r}; links are {sorted(links)}")
    if not (np.isfinite(joint.origin).all() and np.isfinite(joint.axis).all()):
        raise ExportError(f"{what}: joint {joint.name!r} has a non-finite origin or axis")
    if not np.isfinite(joint.initial):
        raise ExportError(f"{what}: joint {joint.name!r} has non-finite initial value {joint.initial}")
    rot = joint.origin[:3, :3]
    rigid = (
        np.allclose(rot.T @ rot, np.eye(3), atol=RIGID_TOL)
        and np.linalg.det(rot) > 0
        and np.allclose(joint.origin[3], (0, 0, 0, 1), atol=RIGID_TOL)
    )
    if not rigid:
        raise ExportError(
            f"{what}: joint {joint.name!r} has an origin that is not a rigid motion "
            "(it scales, shears or mirrors); give the joint a translation/rotation origin"
        )
    if joint.joint_type != "fixed" and not np.linalg.norm(joint.axis) > 1e-12:
        raise ExportError(
            f"{what}: {joint.joint_type} joint {joint.name!r} has a zero axis; give a direction "
            "such as axis='+z' or (0, 0, 1)"
        )
    if joint.limit is not None and not np.isfinite(joint.limit).all():
        raise ExportError(
            f"{what}: joint {joint.name!r} has non-finite limit {joint.limit}; use finite "
            "bounds, or no limit for a continuous joint"
        )
    if joint.limit is not None and not joint.limit[0] <= joint.limit[1]:
        raise ExportError(f"{what}: joint {joint.name!r} has limit {joint.limit} with lower > upper")


def material_name(color, alpha: float) -> str:
    """The name every exporter gives the material of one colour: ``rgba_<8 hex digits>``."""
    return "rgba_" + "".join(f"{round(c * 255):02x}" for c in (*color, alpha))
