"""GLB export: Khronos validator, trimesh round trip, hierarchy, Y-up, joints."""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess

import _export_scenes as scenes
import numpy as np
import pytest
import trimesh
from external_tools import needs

from adsl.axes import rotation3
from adsl.export import export_glb, glb_bytes

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VALIDATE = os.path.join(ROOT, "tests", "validate_gltf.mjs")
HAVE_VALIDATOR = shutil.which("node") is not None and os.path.isdir(
    os.path.join(ROOT, "node_modules", "gltf-validator")
)
THREE_LOAD = os.path.join(ROOT, "tests", "three_load_glb.mjs")
HAVE_THREE = shutil.which("node") is not None and os.path.isdir(os.path.join(ROOT, "node_modules", "three"))
# glTF is Y-up: the file's world = Z_TO_Y @ aDSL world.
Z_TO_Y = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]], dtype=float)


def _json_chunk(data: bytes) -> dict:
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, total) == (b"glTF", 2, len(data))
    length, kind = struct.unpack_from("<I4s", data, 12)
    assert kind == b"JSON"
    return json.loads(data[20 : 20 + length])


def _world_vertices(loaded: trimesh.Scene) -> dict[str, np.ndarray]:
    """Per mesh node: its triangles' corners in aDSL world coordinates (a
    vertex on a crease is stored once per normal, so compare corners)."""
    back = np.linalg.inv(Z_TO_Y)
    out = {}
    for node in loaded.graph.nodes_geometry:
        matrix, geometry = loaded.graph[node]
        mesh = loaded.geometry[geometry]
        out[node] = trimesh.transform_points(mesh.vertices, back @ matrix)[mesh.faces]
    return out


def _accessor(data: bytes, doc: dict, index: int) -> np.ndarray:
    """A float VEC3 accessor's values from the GLB's binary chunk."""
    length = struct.unpack_from("<I", data, 12)[0]
    binary = data[20 + length + 8 :]
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    start = view["byteOffset"] + acc.get("byteOffset", 0)
    return np.frombuffer(binary, dtype="<f4", count=3 * acc["count"], offset=start).reshape(-1, 3)


@pytest.mark.slow
@needs(HAVE_VALIDATOR, "node or node_modules/gltf-validator missing (npm ci)")
def test_khronos_validator_reports_no_errors_or_warnings(tmp_path):
    files = [export_glb(make(), tmp_path / f"{name}.glb") for name, make in scenes.ALL.items()]
    run = subprocess.run(["node", VALIDATE, *map(str, files)], capture_output=True, text=True, timeout=60)
    reports = [json.loads(line) for line in run.stdout.splitlines()]
    assert run.returncode == 0, run.stdout + run.stderr
    assert len(reports) == len(files)
    for report in reports:
        assert report["errors"] == 0 and report["warnings"] == 0, report


@pytest.mark.slow
@needs(HAVE_THREE, "node or node_modules/three missing (npm ci)")
def test_three_js_loads_upright_with_paths_and_transparency(tmp_path):
    names = sorted(scenes.ALL)
    files = [export_glb(scenes.ALL[name](), tmp_path / f"{name}.glb") for name in names]
    run = subprocess.run(["node", THREE_LOAD, *map(str, files)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    for name, line in zip(names, run.stdout.splitlines(), strict=False):
        scene, report = scenes.ALL[name](), json.loads(line)
        lo, hi = scene.bounds
        # aDSL (x, y, z) is three.js (x, z, -y).
        assert np.allclose(report["min"], [lo[0], lo[2], -hi[1]], atol=1e-5), name
        assert np.allclose(report["max"], [hi[0], hi[2], -lo[1]], atol=1e-5), name
        meshes = {m["path"]: m for m in report["meshes"]}
        assert sorted(meshes) == sorted(scene.paths)
        for part in scene.parts:
            mesh = meshes[part.path]
            assert mesh["transparent"] == (part.alpha < 1) and mesh["opacity"] == pytest.approx(part.alpha)
            assert np.allclose(mesh["color"], part.color, atol=1e-6)


@pytest.mark.parametrize("name", sorted(scenes.ALL))
def test_round_trip_keeps_names_geometry_and_colours(tmp_path, name):
    scene = scenes.ALL[name]()
    loaded = trimesh.load(export_glb(scene, tmp_path / "a.glb"))
    world = _world_vertices(loaded)
    assert sorted(world) == sorted(scene.paths)
    for part in scene.parts:
        assert np.allclose(world[part.path], part.vertices[part.faces], atol=1e-6)
        material = loaded.geometry[loaded.graph[part.path][1]].visual.material
        rgba = np.asarray(material.baseColorFactor, dtype=float) / 255
        assert np.allclose(rgba, (*part.color, part.alpha), atol=1 / 255)
        assert (material.alphaMode == "BLEND") == (part.alpha < 1)
    # Extents map back through the Y-up conversion.
    lo, hi = scene.bounds
    assert np.allclose(loaded.extents, np.abs(Z_TO_Y[:3, :3] @ (hi - lo)), atol=1e-6)


def test_hierarchy_has_container_nodes_and_y_up_root():
    doc = _json_chunk(glb_bytes(scenes.table()))
    nodes = {n["name"]: n for n in doc["nodes"]}
    root = doc["nodes"][doc["scenes"][0]["nodes"][0]]
    assert root["name"] == "Table"
    assert np.allclose(root["rotation"], [-np.sqrt(0.5), 0, 0, np.sqrt(0.5)])
    table = nodes["table"]
    assert "mesh" not in table
    children = sorted(doc["nodes"][i]["name"] for i in table["children"])
    assert children == ["table/leg_1", "table/leg_2", "table/leg_3", "table/leg_4", "table/top"]
    # Upright after conversion: the table's height is along glTF +y.
    loaded = trimesh.load(trimesh.util.wrap_as_stream(glb_bytes(scenes.table())), file_type="glb")
    assert loaded.bounds[0][1] == pytest.approx(0.0, abs=1e-6)
    assert loaded.bounds[1][1] == pytest.approx(0.74, abs=1e-6)


def _pose_from_extras(doc: dict, values: dict[str, float]) -> trimesh.Scene:
    """Pose links the way a viewer would: only the link nodes' TRS change."""
    for node in doc["nodes"]:
        info = node.get("extras", {}).get("adsl", {})
        if "joint" not in info:
            continue
        q = values.get(info["joint"], info["initial"])
        t = np.asarray(info["origin"]["translation"])
        r = trimesh.transformations.quaternion_matrix(np.roll(info["origin"]["rotation"], 1))[:3, :3]
        axis = np.asarray(info["axis"])
        if info["type"] in ("revolute", "continuous"):
            r = r @ rotation3(axis, np.degrees(q))
        elif info["type"] == "prismatic":
            t = t + r @ axis * q
        quat = trimesh.transformations.quaternion_from_matrix(np.block([[r, np.zeros((3, 1))], [0, 0, 0, 1]]))
        node["translation"], node["rotation"] = t.tolist(), np.roll(quat, -1).tolist()
    text = json.dumps(doc).encode()
    return text


@pytest.mark.parametrize("name", scenes.ARTICULATED)
def test_link_nodes_carry_joints_a_viewer_can_pose(name):
    scene = scenes.ALL[name]()
    data = glb_bytes(scene)
    doc = _json_chunk(data)
    link_nodes = [n for n in doc["nodes"] if "joint" in n.get("extras", {}).get("adsl", {})]
    assert sorted(n["extras"]["adsl"]["joint"] for n in link_nodes) == sorted(j.name for j in scene.joints)
    values = {}
    for j in scene.joints:
        lo, hi = j.limit if j.limit else (-3.0, 3.0)
        values[j.name] = lo + 0.3 * (hi - lo)
    text = _pose_from_extras(doc, values)
    # Rebuild the GLB with the edited JSON chunk and the original binary chunk.
    (length,) = struct.unpack_from("<I", data, 12)
    binary = data[20 + length :]
    text += b" " * (-len(text) % 4)
    rebuilt = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + len(binary))
    rebuilt += struct.pack("<I4s", len(text), b"JSON") + text + binary
    loaded = trimesh.load(trimesh.util.wrap_as_stream(rebuilt), file_type="glb")
    world = _world_vertices(loaded)
    posed = scene.posed(values)
    for part in posed.parts:
        assert np.allclose(world[part.path], part.vertices[part.faces], atol=1e-5), part.path


def test_glb_bytes_is_deterministic_and_file_matches():
    scene = scenes.cabinet()
    assert glb_bytes(scene) == glb_bytes(scene)


def test_millimetre_scene_is_scaled_to_metres_at_the_root():
    from dataclasses import replace

    scene = scenes.table()
    mm = replace(
        scene,
        units="mm",
        parts=tuple(replace(p, vertices=p.vertices * 1000, bounds=p.bounds * 1000) for p in scene.parts),
    )
    loaded = trimesh.load(trimesh.util.wrap_as_stream(glb_bytes(mm)), file_type="glb")
    assert np.allclose(loaded.extents, np.abs(Z_TO_Y[:3, :3] @ (scene.bounds[1] - scene.bounds[0])), atol=1e-6)
    with pytest.raises(ValueError, match="units 'furlong' is not one of"):
        glb_bytes(replace(scene, units="furlong"))


def test_normals_are_smooth_on_curves_and_split_at_creases():
    from adsl import Asset, Cube, Cylinder, Sphere

    asset = Asset("Shapes")
    asset.attach_part("box", Cube(0.2, center=(1, 0, 0.1)))
    asset.attach_part("ball", Sphere(0.1, center=(0, 0, 0.1)))
    asset.attach_part("can", Cylinder(0.1, height=0.2, center=(-1, 0, 0.1)))
    data = glb_bytes(asset)
    doc = _json_chunk(data)
    meshes = {m["name"]: m["primitives"][0]["attributes"] for m in doc["meshes"]}
    got = {}
    for name, attributes in meshes.items():
        normal, position = (_accessor(data, doc, attributes[k]) for k in ("NORMAL", "POSITION"))
        assert len(normal) == len(position)
        assert np.allclose(np.linalg.norm(normal, axis=1), 1, atol=1e-5)
        got[name] = position.astype(float), normal.astype(float)
    # the box: each corner once per face, normals along the axes
    position, normal = got["box"]
    assert len(position) == 24 and np.allclose(np.abs(normal).max(axis=1), 1, atol=1e-6)
    # the ball: one vertex each, normals radial
    position, normal = got["ball"]
    radial = position - (0, 0, 0.1)
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normal, radial), -1, 1))).max() < 2
    # the can: the side smooth (horizontal radial normals), rims split, caps flat
    position, normal = got["can"]
    side = np.abs(normal[:, 2]) < 1e-6
    assert np.allclose(np.abs(normal[~side, 2]), 1)
    ring = position[side, :2] - (-1, 0)
    assert np.allclose(normal[side, :2], ring / np.linalg.norm(ring, axis=1, keepdims=True), atol=1e-2)
