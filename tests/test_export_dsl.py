"""Exporters fed aDSL Assets directly, plus property tests of the frame maths."""

from __future__ import annotations

import json
import math
import struct
import xml.etree.ElementTree as ET

import _export_programs as programs
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

import adsl
from adsl.axes import rotation3
from adsl.evaluate import evaluate
from adsl.export import export_urdf, glb_bytes
from adsl.export._frames import quaternion_xyzw, rpy
from adsl.export.lint import is_closed


def _doc(data: bytes) -> dict:
    (length,) = struct.unpack_from("<I", data, 12)
    return json.loads(data[20 : 20 + length])


def test_assets_export_through_the_lazy_package_names(tmp_path):
    asset = programs.cabinet()
    glb = adsl.export_glb(asset, tmp_path / "cabinet.glb")
    urdf = adsl.export_urdf(asset, tmp_path / "cabinet.urdf")
    obj = adsl.export_mesh(asset, tmp_path / "cabinet.obj")
    assert trimesh.load(glb).graph.nodes_geometry
    assert len(trimesh.load(obj, force="mesh").faces) == evaluate(asset).triangle_count
    robot = ET.parse(urdf).getroot()
    assert [l.get("name") for l in robot.findall("link")] == ["Cabinet", "door", "door_handle", "drawer"]
    joints = {j.get("name"): (j.get("type"), j.find("parent").get("link")) for j in robot.findall("joint")}
    assert joints == {
        "door": ("revolute", "Cabinet"),
        "door_handle": ("revolute", "door"),
        "drawer": ("prismatic", "Cabinet"),
    }


@pytest.mark.parametrize("fmt", ["glb", "obj", "stl", "ply", "urdf"])
def test_an_empty_boolean_part_stops_every_export_by_name(tmp_path, fmt):
    a = adsl.Asset("Shelf")
    a.attach_part("board", adsl.Cube((1, 0.3, 0.02), center=(0, 0, 0.01)))
    a.attach_part("ghost", adsl.boolean_difference(adsl.Cube(0.2), adsl.Cube(0.5)))
    export = adsl.export_urdf if fmt == "urdf" else adsl.export_mesh if fmt != "glb" else adsl.export_glb
    with pytest.raises(ValueError, match=r"part 'ghost' is an empty boolean result .*fix or remove it"):
        export(a, tmp_path / f"shelf.{fmt}")
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_table_with_books_glb_keeps_the_hierarchy():
    doc = _doc(glb_bytes(programs.table_with_books()))
    by_name = {n["name"]: n for n in doc["nodes"]}
    root = doc["nodes"][0]
    assert root["name"] == "TableWithBooks"
    assert sorted(doc["nodes"][i]["name"] for i in root["children"]) == ["books", "table"]
    table_children = sorted(doc["nodes"][i]["name"] for i in by_name["table"]["children"])
    assert table_children == ["table/leg_1", "table/leg_2", "table/leg_3", "table/leg_4", "table/tabletop"]
    books = [m for m in doc["materials"] if m.get("alphaMode") == "BLEND"]
    assert len(books) == 1 and books[0]["pbrMetallicRoughness"]["baseColorFactor"][3] == pytest.approx(0.8)


def test_laptop_glb_link_node_is_also_the_lid_mesh():
    doc = _doc(glb_bytes(programs.laptop()))
    lid = next(n for n in doc["nodes"] if n["name"] == "lid")
    info = lid["extras"]["adsl"]
    assert "mesh" in lid and info["joint"] == "lid" and info["initial"] == pytest.approx(1.83)
    assert info["axis"] == pytest.approx([-1, 0, 0]) and info["limit"] == pytest.approx([0, 2.18])


def test_asset_left_empty_by_a_boolean_is_refused(tmp_path):
    from adsl.core import Asset, boolean_intersection, cube

    asset = Asset(label="Nothing left")
    asset.attach_part("gone", boolean_intersection(cube((1, 1, 1)), cube((1, 1, 1), center=(5, 0, 0))))
    for export in (adsl.export_glb, adsl.export_mesh, adsl.export_urdf):
        suffix = {"export_glb": ".glb", "export_mesh": ".stl", "export_urdf": ".urdf"}[export.__name__]
        with pytest.raises(ValueError, match="no triangles|no geometry|empty"):
            export(asset, tmp_path / f"x{suffix}")
    assert list(tmp_path.iterdir()) == []


def test_urdf_units_from_a_centimetre_scene(tmp_path):
    from dataclasses import replace

    scene = evaluate(programs.laptop())
    cm = replace(scene, units="cm")
    robot = ET.parse(export_urdf(cm, tmp_path / "l.urdf")).getroot()
    joint = robot.find("joint/origin")
    assert [float(v) for v in joint.get("xyz").split()] == pytest.approx([0, 0, 0.0002])


angles = st.floats(-math.pi, math.pi, allow_nan=False)


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(angles, st.floats(-math.pi / 2, math.pi / 2), angles)
def test_rpy_reproduces_the_rotation(roll, pitch, yaw):
    rot = trimesh.transformations.euler_matrix(roll, pitch, yaw, "sxyz")[:3, :3]
    r, p, y = rpy(rot)
    back = trimesh.transformations.euler_matrix(r, p, y, "sxyz")[:3, :3]
    assert np.allclose(back, rot, atol=1e-9)


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3), angles)
def test_quaternion_reproduces_the_rotation(axis, angle):
    axis = np.asarray(axis)
    if np.linalg.norm(axis) < 1e-3:
        axis = np.array([0.0, 0.0, 1.0])
    rot = rotation3(axis / np.linalg.norm(axis), np.degrees(angle))
    x, y, z, w = quaternion_xyzw(rot)
    back = trimesh.transformations.quaternion_matrix([w, x, y, z])[:3, :3]
    assert np.allclose(back, rot, atol=1e-9) and w >= 0


@settings(max_examples=50, deadline=None)
@given(st.integers(1, 6), st.floats(0.0, 2.0), st.booleans())
def test_touching_closed_boxes_count_as_closed(n, gap, drop_face):
    boxes = []
    for i in range(n):
        b = trimesh.creation.box(extents=(1, 1, 1))
        b.apply_translation((i * (1 + gap), 0, 0))  # gap 0: boxes share faces and edges
        boxes.append(b)
    mesh = trimesh.util.concatenate(boxes)
    faces = mesh.faces[:-1] if drop_face else mesh.faces
    assert is_closed(mesh.vertices, faces) is (not drop_face)
