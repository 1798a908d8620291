"""The viewer manifest: one JSON document the browser page draws and poses.

The page never guesses kinematics. The manifest carries every joint exactly as
:class:`adsl.scene.JointSpec` has it (``origin`` as a row-major 4x4 in the
parent link frame, ``axis_local`` in the joint frame, limits, initial value),
and every part's mesh *in its link frame*, so the page computes each link's
world frame as ``parent @ origin @ motion(q)`` and uses it as the mesh's
matrix, the same way :meth:`Scene.link_frames` does.

Meshes travel as base64 little-endian ``float32`` positions and ``uint32``
indices: compact, and decoded with one ``Float32Array`` view in the page.
"""

from __future__ import annotations

import base64
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from adsl.materials import MATERIALS
from adsl.pictures import png_bytes
from adsl.scene import Scene
from adsl.textures import picture_over, textured_pieces, wrap_modes

__all__ = ["MANIFEST_FORMAT", "MANIFEST_VERSION", "viewer_manifest", "decode_array"]

MANIFEST_FORMAT = "adsl-viewer"
MANIFEST_VERSION = 1


def _b64(array: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def decode_array(data: str, dtype: str, columns: int) -> np.ndarray:
    """Inverse of the manifest's array encoding (used by tests and tools)."""
    return np.frombuffer(base64.b64decode(data), dtype=dtype).reshape(-1, columns)


def _joint_range(joint) -> tuple[float, float] | None:
    """The slider range: the joint's limits, a full turn for continuous joints."""
    if joint.joint_type == "fixed":
        return None
    if joint.limit is not None:
        return joint.limit
    if joint.joint_type in ("revolute", "continuous"):
        return (-float(np.pi), float(np.pi))
    return None  # an unlimited prismatic joint has no natural slider range


def viewer_manifest(
    scene: Scene,
    *,
    asset_id: str | None = None,
    version: int | None = None,
    versions: Iterable[Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """Everything the viewer page needs to draw and articulate ``scene``.

    ``asset_id``/``version`` name where it came from (shown in the page and
    used for the version picker); ``versions`` lists the asset's history as
    ``{"version": n, "status": ..., "created": ...}`` items.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"viewer_manifest needs an adsl.scene.Scene, got {type(scene).__name__}")
    rest = scene.link_frames(None)
    inverse_rest = {name: np.linalg.inv(frame) for name, frame in rest.items()}

    parts = []
    pictures: list[dict[str, Any]] = []
    picture_index: dict[tuple, int] = {}
    for p in scene.parts:
        to_link = inverse_rest.get(p.link, np.eye(4))
        entry = {
            "path": p.path,
            "link": p.link,
            "kind": p.kind,
            "label": p.label,
            "color": [round(c, 6) for c in p.color],
            "alpha": p.alpha,
            "material": _look(p.material),
            "box": p.bounds.tolist(),
            "deviation": p.deviation,
            "triangles": p.triangle_count,
        }
        if p.textures:
            entry.update(_textured(p, to_link, pictures, picture_index))
        else:
            local = p.vertices @ to_link[:3, :3].T + to_link[:3, 3]
            entry.update(positions=_b64(local, "<f4"), indices=_b64(p.faces, "<u4"))
        parts.append(entry)
    joints = []
    for j in scene.joints:
        span = _joint_range(j)
        joints.append(
            {
                "name": j.name,
                "type": j.joint_type,
                "parent": j.parent,
                "child": j.child,
                "path": j.path,
                "origin": j.origin.reshape(-1).tolist(),
                "axis_local": j.axis_local.tolist(),
                "limit": list(j.limit) if j.limit is not None else None,
                "range": list(span) if span is not None else None,
                "initial": j.initial,
            }
        )
    return {
        "format": MANIFEST_FORMAT,
        "version": MANIFEST_VERSION,
        "asset_id": asset_id,
        "asset_version": version,
        "versions": [dict(v) for v in versions] if versions is not None else [],
        "label": scene.label,
        "units": scene.units,
        "bounds": scene.bounds.tolist(),
        "links": [{"name": link.name, "path": link.path, "parent_joint": link.parent_joint} for link in scene.links],
        "joints": joints,
        "parts": parts,
        "labels": dict(scene.labels),
        "triangles": scene.triangle_count,
        "pictures": pictures,
    }


def _look(preset: str | None) -> dict[str, Any]:
    """The PBR values the GLB gives the part (adsl.export.glb), for MeshPhysicalMaterial."""
    look = MATERIALS.get(preset) if preset else None
    if look is None:
        return {"metalness": 0.0, "roughness": 0.6, "transmission": 0.0, "emissive": [0.0, 0.0, 0.0]}
    return {
        "metalness": look.metalness,
        "roughness": look.roughness,
        "transmission": look.transmission,
        "emissive": list(look.emissive),
    }


def _textured(part, to_link: np.ndarray, pictures: list, index: dict) -> dict[str, Any]:
    """A textured part as pieces (adsl.textures): corners with their normals and
    UVs (v up, as three.js wants with flipY), one group per picture, the pictures
    as PNG data URLs shared across parts (laid over the part's colour)."""
    (corners, normals), pieces = textured_pieces(part.vertices, part.faces, part.textures)
    chunks = [(corners, normals, np.zeros((len(corners), 3, 2)), None)] if len(corners) else []
    chunks += [(c, n, uv, t) for t, c, n, uv in pieces]
    groups, start = [], 0
    for c, _, _, texture in chunks:
        k = None
        if texture is not None:
            key = (id(texture.picture), tuple(part.color), wrap_modes(texture))
            if key not in index:
                png = png_bytes(picture_over(texture, part.color))
                index[key] = len(pictures)
                pictures.append(
                    {
                        "src": "data:image/png;base64," + base64.b64encode(png).decode("ascii"),
                        "wrap": list(wrap_modes(texture)),
                    }
                )
            k = index[key]
        groups.append(
            {
                "start": start,
                "count": 3 * len(c),
                "picture": k,
                **({"material": _look(texture.material)} if texture is not None and texture.material else {}),
            }
        )
        start += 3 * len(c)
    positions = np.concatenate([c for c, *_ in chunks]).reshape(-1, 3)
    local = positions @ to_link[:3, :3].T + to_link[:3, 3]
    local_normals = np.concatenate([n for _, n, *_ in chunks]).reshape(-1, 3) @ to_link[:3, :3].T
    uv = np.concatenate([u for _, _, u, _ in chunks]).reshape(-1, 2)
    return {
        "positions": _b64(local, "<f4"),
        "indices": _b64(np.arange(len(local)), "<u4"),
        "normals": _b64(local_normals, "<f4"),
        "uv": _b64(uv, "<f4"),
        "groups": groups,
    }
