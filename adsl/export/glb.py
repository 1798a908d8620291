"""Binary glTF 2.0 (``.glb``) export of a Scene, written directly.

Axis convention
---------------
aDSL is Z-up (``+x`` right, ``+y`` back, ``+z`` up); glTF is Y-up with
``+z`` towards the viewer. Vertices keep aDSL coordinates and the single
root node carries the conversion, a rotation of -90 degrees about ``x``
(quaternion ``[-0.7071068, 0, 0, 0.7071068]``): aDSL ``+z`` becomes glTF
``+y`` and aDSL front (``-y``) becomes glTF front (``+z``). glTF lengths
are metres: a scene in other units (``Scene.units``, e.g. ``"mm"``) gets a
uniform ``scale`` on the root node as well, so vertices and joint data stay in
scene units.

Node structure
--------------
* The root node is named after the asset label and stands for the base link.
* Below it, one node per hierarchy path: container nodes for path prefixes
  (``table``) and one mesh node per leaf part (``table/leg_1``), each named by
  its full path, so names are unique and the hierarchy is kept.
* Every link other than the base is the node of its path (``lid``,
  ``cabinet/door``); its local transform is the link frame relative to its
  parent link at the joint's ``initial`` value, i.e. ``origin @ motion(q)``.
  Meshes below a link node are stored in that link's frame, so the file
  shows the asset posed at the initial values and a viewer can move a link
  by rewriting only that node's transform.
* ``extras.adsl`` holds machine-readable data:
  root: ``{"format": 1, "label", "units", "up": "+z", "links": {link: node},
  "joints": [joint names]}``; link node: ``{"link", "joint", "type",
  "parent", "axis", "origin": {"translation", "rotation"}, "limit",
  "initial"}`` where ``axis`` is the unit axis in the joint frame and
  ``origin`` the node transform at ``q = 0`` (glTF TRS, quaternion
  ``[x, y, z, w]``). To pose a link at ``q``: rotation = origin.rotation *
  axis_angle(axis, q) for revolute/continuous; translation =
  origin.translation + origin.rotation * (axis * q) for prismatic.
  Mesh nodes: ``{"path", "link", "kind", "label"}``. three.js copies
  extras to ``object.userData`` and strips ``/`` from node names
  (``door/panel`` becomes ``doorpanel``), so viewers should key parts by
  ``userData.adsl.path``.

Meshes carry positions, normals and indices. The normals are smooth across
curved surfaces and split at creases (:mod:`adsl.shading`): a vertex on a
box edge or a rim is stored once per face direction, so viewers shade a lathe
or a sphere smoothly and keep edges sharp. Each part gets
a material with its colour (``baseColorFactor``, the DSL's RGB values as
given; glTF reads them as linear, as Blender's base colour does), metallic 0,
and ``alphaMode: BLEND`` when its alpha is below 1. A part with a material
preset gets the preset's roughness and metalness, emission for a bulb and
``KHR_materials_transmission`` for glass.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass, field

import numpy as np

from adsl.errors import ExportError
from adsl.export._frames import apply, quaternion_xyzw
from adsl.export._io import output_path, write_files
from adsl.export._prepare import material_name, scene_for_export, unit_scale
from adsl.materials import MATERIALS
from adsl.pictures import png_bytes
from adsl.scene import ROOT_LINK, Scene
from adsl.shading import corner_normals, split_by_normals
from adsl.textures import picture_over, textured_pieces, wrap_modes

__all__ = ["export_glb", "glb_bytes", "Y_UP_ROTATION"]

# -90 deg about x: aDSL Z-up -> glTF Y-up.
Y_UP_ROTATION = [-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)]
TRANSMISSION = "KHR_materials_transmission"  # glass: light passes through

_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963
_FLOAT = 5126
_UNSIGNED_SHORT = 5123
_UNSIGNED_INT = 5125


def export_glb(obj, path) -> str:
    """Write ``obj`` (Asset or Scene) as a ``.glb`` file; returns the path."""
    path = output_path(path, (".glb",), "export_glb")
    write_files({path: glb_bytes(obj)})
    return path


def glb_bytes(obj) -> bytes:
    """``obj`` (Asset or Scene) as the bytes of a binary glTF 2.0 file."""
    scene = scene_for_export(obj, "glb_bytes")
    return _GlbWriter(scene).build()


@dataclass
class _Node:
    name: str
    link: str  # the link whose frame this node's world frame is
    children: list[str] = field(default_factory=list)
    part: object = None
    is_link: bool = False
    local: np.ndarray = field(default_factory=lambda: np.eye(4))


class _GlbWriter:
    def __init__(self, scene: Scene):
        self.scene = scene
        self.frames = scene.link_frames()
        self.joint_of = {j.child: j for j in scene.joints}
        self.bin = bytearray()
        self.buffer_views: list[dict] = []
        self.accessors: list[dict] = []
        self.images: list[dict] = []
        self.textures: list[dict] = []
        self.samplers: list[dict] = []
        self.image_index: dict[tuple, int] = {}  # (picture, colour, wrap) -> texture index

    # -- node tree -----------------------------------------------------
    def _tree(self) -> tuple[str, dict[str, _Node]]:
        scene = self.scene
        parts = {p.path: p for p in scene.parts}
        link_paths = {}
        for link in scene.links:
            if link.name != ROOT_LINK:
                link_paths[link.path or link.name] = link.name
        paths: dict[str, None] = {}
        for p in list(parts) + list(link_paths):
            segments = p.split("/")
            for i in range(1, len(segments) + 1):
                paths.setdefault("/".join(segments[:i]), None)
        root = scene.label or "asset"
        while root in paths:
            root += "_root"
        nodes = {root: _Node(root, ROOT_LINK)}
        link_node = {ROOT_LINK: root}
        for path in sorted(paths, key=lambda s: s.count("/")):
            if path in link_paths:
                nodes[path] = _Node(path, link_paths[path], is_link=True)
                link_node[link_paths[path]] = path
            else:
                nodes[path] = _Node(path, None)
            nodes[path].part = parts.get(path)
        # Owners: a link node owns itself, a part its link, a container its path parent's link.
        for path in sorted(paths, key=lambda s: s.count("/")):
            node = nodes[path]
            if node.link is None:
                if node.part is not None:
                    node.link = node.part.link
                else:
                    parent = path.rpartition("/")[0]
                    node.link = nodes[parent].link if parent else ROOT_LINK
        for path in sorted(paths, key=lambda s: s.count("/")):
            node = nodes[path]
            parent = path.rpartition("/")[0] or root
            want = self.joint_of[node.link].parent if node.is_link else node.link
            if nodes[parent].link != want:
                # The path hierarchy disagrees with the link tree: hang the node
                # under the link it must move with, so poses stay correct.
                parent = link_node[want]
            nodes[parent].children.append(path)
            if node.is_link:
                node.local = np.linalg.inv(self.frames[want]) @ self.frames[node.link]
        return root, nodes

    # -- binary buffer -------------------------------------------------
    def _view(self, data: bytes, target: int) -> int:
        self.bin.extend(b"\0" * (-len(self.bin) % 4))
        self.buffer_views.append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data), "target": target})
        self.bin.extend(data)
        return len(self.buffer_views) - 1

    def _primitive(
        self, vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray, uv: np.ndarray | None = None
    ) -> dict:
        texcoord = None
        if uv is not None:
            t = np.ascontiguousarray(uv, dtype="<f4")
            self.accessors.append(
                {
                    "bufferView": self._view(t.tobytes(), _ARRAY_BUFFER),
                    "componentType": _FLOAT,
                    "count": len(t),
                    "type": "VEC2",
                }
            )
            texcoord = len(self.accessors) - 1
        n = np.ascontiguousarray(normals, dtype="<f4")
        self.accessors.append(
            {
                "bufferView": self._view(n.tobytes(), _ARRAY_BUFFER),
                "componentType": _FLOAT,
                "count": len(n),
                "type": "VEC3",
            }
        )
        v = np.ascontiguousarray(vertices, dtype="<f4")
        pos = self._view(v.tobytes(), _ARRAY_BUFFER)
        self.accessors.append(
            {
                "bufferView": pos,
                "componentType": _FLOAT,
                "count": len(v),
                "type": "VEC3",
                "min": [float(c) for c in v.min(axis=0)],
                "max": [float(c) for c in v.max(axis=0)],
            }
        )
        small = len(v) < 65535
        idx = np.ascontiguousarray(faces.reshape(-1), dtype="<u2" if small else "<u4")
        view = self._view(idx.tobytes(), _ELEMENT_ARRAY_BUFFER)
        self.accessors.append(
            {
                "bufferView": view,
                "componentType": _UNSIGNED_SHORT if small else _UNSIGNED_INT,
                "count": int(idx.size),
                "type": "SCALAR",
            }
        )
        count = len(self.accessors)
        attributes = {"POSITION": count - 2, "NORMAL": count - 3}
        if texcoord is not None:
            attributes["TEXCOORD_0"] = texcoord
        return {"attributes": attributes, "indices": count - 1}

    def _picture_material(self, part, texture) -> dict:
        """A material showing ``texture``'s picture over the part's colour (one image per
        distinct picture and colour, PNG in the binary buffer)."""
        key = (id(texture.picture), tuple(part.color), wrap_modes(texture))
        if key not in self.image_index:
            png = png_bytes(picture_over(texture, part.color))
            self.buffer_views.append({"buffer": 0, "byteOffset": self._align(), "byteLength": len(png)})
            self.bin.extend(png)
            self.images.append({"bufferView": len(self.buffer_views) - 1, "mimeType": "image/png"})
            wrap_s, wrap_t = wrap_modes(texture)
            sampler = {"magFilter": 9729, "minFilter": 9987, "wrapS": wrap_s, "wrapT": wrap_t}  # linear, mipmapped
            if sampler not in self.samplers:
                self.samplers.append(sampler)
            self.textures.append({"sampler": self.samplers.index(sampler), "source": len(self.images) - 1})
            self.image_index[key] = len(self.textures) - 1
        finish = texture.material or part.material
        mat = _material((1.0, 1.0, 1.0), part.alpha, finish)
        mat["name"] = f"picture{self.image_index[key]}" + (f"_{finish}" if finish else "")
        mat["pbrMetallicRoughness"]["baseColorTexture"] = {"index": self.image_index[key]}
        return mat

    def _align(self) -> int:
        self.bin.extend(b"\0" * (-len(self.bin) % 4))
        return len(self.bin)

    # -- document ------------------------------------------------------
    def build(self) -> bytes:
        root, nodes = self._tree()
        order = []  # depth-first, so a node's index is known before its children's

        def walk(name):
            order.append(name)
            for child in nodes[name].children:
                walk(child)

        walk(root)
        index = {name: i for i, name in enumerate(order)}
        if len(index) != len(nodes):
            raise ExportError(
                "glb_bytes: the scene's part paths and its link tree contradict each other "
                "(a link hangs below one of its own descendants)"
            )
        materials: list[dict] = []
        material_index: dict[tuple, int] = {}
        meshes: list[dict] = []
        gltf_nodes: list[dict] = []
        for name in order:
            node = nodes[name]
            entry: dict = {"name": name}
            if node.children:
                entry["children"] = [index[c] for c in node.children]
            if name == root:
                entry["rotation"] = Y_UP_ROTATION
                scale = unit_scale(self.scene.units, "glb_bytes")
                if scale != 1.0:
                    entry["scale"] = [scale] * 3
                entry["extras"] = {"adsl": self._root_extras(root, nodes)}
            elif node.is_link:
                t, q = _trs(node.local)
                entry["translation"], entry["rotation"] = t, q
                entry["extras"] = {"adsl": self._link_extras(node.link)}
            part = node.part
            if part is not None:
                # Stored in the frame of the node's link (the part's, unless the
                # scene's paths and links disagree), so the world pose is exact.
                to_link = np.linalg.inv(self.frames[node.link])
                key = (*part.color, part.alpha, part.material)
                prims = []
                for vertices, faces, normals, uv, texture in _pieces(part):
                    prim = self._primitive(
                        apply(to_link, vertices),
                        faces,
                        normals @ to_link[:3, :3].T,
                        None if uv is None else np.column_stack([uv[:, 0], 1.0 - uv[:, 1]]),
                    )
                    if texture is None:
                        if key not in material_index:
                            material_index[key] = len(materials)
                            materials.append(_material(part.color, part.alpha, part.material))
                        prim["material"] = material_index[key]
                    else:  # glTF puts v = 0 at the image's top row
                        prim["material"] = len(materials)
                        materials.append(self._picture_material(part, texture))
                    prims.append(prim)
                entry["mesh"] = len(meshes)
                meshes.append({"name": part.path, "primitives": prims})
                extras = entry.setdefault("extras", {}).setdefault("adsl", {})
                extras.update(path=part.path, link=part.link, kind=part.kind, label=part.label)
            gltf_nodes.append(entry)
        doc = {
            "asset": {"version": "2.0", "generator": "adsl-mcp"},
            "scene": 0,
            "scenes": [{"name": self.scene.label or "asset", "nodes": [0]}],
            "nodes": gltf_nodes,
            "meshes": meshes,
            "materials": materials,
            **({"extensionsUsed": [TRANSMISSION]} if any("extensions" in m for m in materials) else {}),
            **({"images": self.images, "textures": self.textures, "samplers": self.samplers} if self.images else {}),
            "accessors": self.accessors,
            "bufferViews": self.buffer_views,
            "buffers": [{"byteLength": len(self.bin)}],
        }
        return _pack(doc, bytes(self.bin))

    def _root_extras(self, root: str, nodes: dict[str, _Node]) -> dict:
        links = {n.link: name for name, n in nodes.items() if n.is_link}
        return {
            "format": 1,
            "label": self.scene.label,
            "units": self.scene.units,
            "up": "+z",
            "root_rotation": "-90 deg about x (aDSL Z-up to glTF Y-up)",
            "links": {ROOT_LINK: root, **links},
            "joints": [j.name for j in self.scene.joints],
        }

    def _link_extras(self, link: str) -> dict:
        j = self.joint_of[link]
        axis = j.axis_local
        n = np.linalg.norm(axis)
        t, q = _trs(j.origin)
        return {
            "link": link,
            "joint": j.name,
            "type": j.joint_type,
            "parent": j.parent,
            "axis": [float(c) for c in (axis / n if n > 0 else axis)],
            "origin": {"translation": t, "rotation": q},
            "limit": list(j.limit) if j.limit is not None else None,
            "initial": j.initial,
        }


def _pieces(part):
    """(vertices, faces, normals, uv or None, texture or None) per primitive of ``part``:
    one for an untextured part; with pictures, the uncovered rest and one per picture,
    each vertex stored once per distinct (normal, uv)."""
    if not part.textures:
        vertices, faces, normals = split_by_normals(part.vertices, part.faces, seams=part.kind == "boolean")
        return [(vertices, faces, normals, None, None)]
    part_normals = corner_normals(part.vertices, part.faces, seams=part.kind == "boolean")
    (corners, normals), pieces = textured_pieces(part.vertices, part.faces, part.textures, part_normals)
    out = [(*_weld(corners, normals), None, None)] if len(corners) else []
    out += [(*_weld(c, n, uv), texture) for texture, c, n, uv in pieces]
    return out


def _weld(corners: np.ndarray, normals: np.ndarray, uv: np.ndarray | None = None):
    """Indexed (vertices, faces, normals[, uv]) from (m, 3, *) corner arrays, merging equal corners."""
    columns = [corners.reshape(-1, 3), normals.reshape(-1, 3)] + ([] if uv is None else [uv.reshape(-1, 2)])
    flat = np.concatenate(columns, axis=1)
    scale = np.maximum(np.abs(flat).max(axis=0), 1e-30)
    key = np.round(flat / scale * 1e7).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    n = columns[1][first]
    zero = np.linalg.norm(n, axis=1) < 0.5
    n[zero] = (0.0, 0.0, 1.0)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    out = (columns[0][first], inverse.reshape(-1, 3), n)
    return out if uv is None else (*out, columns[2][first])


def _trs(matrix: np.ndarray) -> tuple[list[float], list[float]]:
    return [float(c) for c in matrix[:3, 3]], quaternion_xyzw(matrix[:3, :3])


def _material(color, alpha: float, preset: str | None = None) -> dict:
    """A glTF material; a preset (:mod:`adsl.materials`) adds its roughness,
    metalness, emission and transmission."""
    look = MATERIALS[preset] if preset is not None else None
    mat = {
        "name": material_name(color, alpha) + (f"_{preset}" if preset else ""),
        "pbrMetallicRoughness": {
            "baseColorFactor": [*map(float, color), float(alpha)],
            "metallicFactor": look.metalness if look else 0.0,
            "roughnessFactor": look.roughness if look else 0.6,
        },
    }
    if alpha < 1.0:
        mat["alphaMode"] = "BLEND"
    if look and any(look.emissive):
        mat["emissiveFactor"] = [float(c) for c in look.emissive]
    if look and look.transmission > 0:
        mat["extensions"] = {TRANSMISSION: {"transmissionFactor": look.transmission}}
    return mat


def _pack(doc: dict, binary: bytes) -> bytes:
    text = json.dumps(doc, separators=(",", ":"), allow_nan=False).encode("utf-8")
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return b"".join(
        [
            struct.pack("<4sII", b"glTF", 2, total),
            struct.pack("<I4s", len(text), b"JSON"),
            text,
            struct.pack("<I4s", len(binary), b"BIN\0"),
            binary,
        ]
    )
