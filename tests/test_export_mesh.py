"""Single-file mesh export (OBJ/MTL, STL, PLY) and the exporters' bad-input rules."""

from __future__ import annotations

import os
from dataclasses import replace

import _export_scenes as scenes
import numpy as np
import pytest
import trimesh

from adsl.export import export_glb, export_mesh, export_urdf, glb_bytes
from adsl.scene import Part, Scene


def test_obj_has_one_object_per_part_with_mtl_colours(tmp_path):
    scene = scenes.cabinet()
    path = export_mesh(scene, tmp_path / "cabinet.obj")
    assert os.path.exists(tmp_path / "cabinet.mtl")
    assert "mtllib cabinet.mtl" in open(path).read()
    merged = trimesh.load(path, force="mesh")
    assert len(merged.faces) == scene.triangle_count
    assert np.allclose(merged.bounds, scene.bounds, atol=1e-6)
    loaded = trimesh.load(path, group_material=False, split_object=True)
    assert len(loaded.geometry) == len(scene.parts)
    colours = {tuple(np.round(g.visual.material.diffuse[:3] / 255, 2)) for g in loaded.geometry.values()}
    assert colours == {tuple(np.round(p.color, 2)) for p in scene.parts}
    mtl = open(tmp_path / "cabinet.mtl").read()
    assert "d 0.4" in mtl  # the translucent panel keeps its alpha


def test_stl_is_binary_with_every_triangle(tmp_path):
    scene = scenes.rotated_arm()
    path = export_mesh(scene, tmp_path / "arm.stl")
    raw = open(path, "rb").read()
    assert not raw.startswith(b"solid")
    assert len(raw) == 84 + 50 * scene.triangle_count
    mesh = trimesh.load(path)
    assert len(mesh.faces) == scene.triangle_count
    assert np.allclose(
        mesh.bounds,
        np.stack(
            [np.min([p.vertices.min(0) for p in scene.parts], 0), np.max([p.vertices.max(0) for p in scene.parts], 0)]
        ),
        atol=1e-6,
    )
    # Each part is closed, so the volumes add up.
    assert mesh.volume == pytest.approx(sum(p.volume() for p in scene.parts), rel=1e-5)


def test_ply_keeps_vertex_colours(tmp_path):
    scene = scenes.laptop()
    mesh = trimesh.load(export_mesh(scene, tmp_path / "laptop.ply"), process=False)
    assert len(mesh.faces) == scene.triangle_count
    assert len(mesh.vertices) == sum(len(p.vertices) for p in scene.parts)
    colours = {tuple(c) for c in mesh.visual.vertex_colors.tolist()}
    expected = {tuple(int(round(c * 255)) for c in (*p.color, p.alpha)) for p in scene.parts}
    assert colours == expected


def test_glb_suffix_goes_through_export_glb(tmp_path):
    scene = scenes.table()
    path = export_mesh(scene, tmp_path / "t.glb")
    assert open(path, "rb").read() == glb_bytes(scene)


def test_unknown_suffix_names_the_valid_ones(tmp_path):
    with pytest.raises(ValueError, match=r"\.fbx.*\.obj, \.stl, \.ply, \.glb"):
        export_mesh(scenes.table(), tmp_path / "t.fbx")
    assert os.listdir(tmp_path) == []


def _empty_part_scene():
    good = scenes.table()
    hole = Part("table/cutout", "base", np.zeros((0, 3)), np.zeros((0, 3), dtype=int), kind="boolean")
    return replace(good, parts=good.parts + (hole,))


def _nan_scene():
    good = scenes.table()
    bad = good.parts[0]
    v = bad.vertices.copy()
    v[0, 0] = np.nan
    return replace(good, parts=(replace(bad, vertices=v),) + good.parts[1:])


BAD = {
    "empty asset": (lambda: Scene(label="Nothing", parts=()), "has no geometry"),
    "empty boolean": (_empty_part_scene, r"part 'table/cutout' has no triangles"),
    "non-finite": (_nan_scene, r"part 'table/top' has non-finite"),
}

EXPORTERS = {
    "glb": lambda s, d: export_glb(s, d / "x.glb"),
    "obj": lambda s, d: export_mesh(s, d / "x.obj"),
    "stl": lambda s, d: export_mesh(s, d / "x.stl"),
    "ply": lambda s, d: export_mesh(s, d / "x.ply"),
    "urdf": lambda s, d: export_urdf(s, d / "x.urdf"),
}


@pytest.mark.parametrize("bad", sorted(BAD))
@pytest.mark.parametrize("fmt", sorted(EXPORTERS))
def test_bad_input_raises_and_writes_nothing(tmp_path, bad, fmt):
    make, message = BAD[bad]
    with pytest.raises(ValueError, match=message):
        EXPORTERS[fmt](make(), tmp_path / "new_dir")
    assert os.listdir(tmp_path) == []  # not even the target directory


def test_failed_write_leaves_old_file_and_no_temp(tmp_path, monkeypatch):
    target = tmp_path / "t.stl"
    export_mesh(scenes.table(), target)
    before = target.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        export_mesh(scenes.laptop(), target)
    assert target.read_bytes() == before
    assert os.listdir(tmp_path) == ["t.stl"]


def test_non_scene_input_is_a_clear_type_error(tmp_path):
    pytest.importorskip("adsl.evaluate")
    with pytest.raises((TypeError, ValueError), match="Scene|Asset"):
        export_glb(42, tmp_path / "x.glb")


def test_exported_files_get_the_modes_open_would_give(tmp_path):
    # mkstemp's private 0600 must not leak into files meant for other tools and users.
    old = os.umask(0o027)
    try:
        scene = scenes.table()
        export_glb(scene, tmp_path / "t.glb")
        export_mesh(scene, tmp_path / "t.obj")
        export_mesh(scene, tmp_path / "t.stl")
        urdf = export_urdf(scene, tmp_path / "bundle" / "robot.urdf")
    finally:
        os.umask(old)
    for path in [*tmp_path.glob("t.*"), tmp_path / "bundle" / "robot.urdf"]:
        assert os.stat(path).st_mode & 0o777 == 0o640, (path, oct(os.stat(path).st_mode))
    assert os.path.exists(urdf)
