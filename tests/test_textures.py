"""Pictures on surfaces: set_texture, decal, picture (adsl/textures.py, adsl/pictures.py).

The UVs are made on the trusted side from each part's triangles and the
texture's frame, so the properties below are checked on real meshes: decals
stay inside the unit square and cover exactly the area they claim, pictures
ride along with every move, the renderer shows the picture's own colours in
the right place, and GLBs with pictures pass the Khronos validator.
"""

from __future__ import annotations

import io
import json
import math
import subprocess
import zipfile

import numpy as np
import pytest
from external_tools import needs
from hypothesis import given, settings
from hypothesis import strategies as st
from test_export_glb import HAVE_VALIDATOR, VALIDATE

from adsl import Asset, Cube, Cylinder, Sphere, Tube, decal, picture, rotate_shape, set_texture, translate_shape
from adsl.errors import DslArgumentError, DslTypeError
from adsl.evaluate import evaluate
from adsl.pictures import MAX_SIDE, as_picture, png_bytes
from adsl.scene import Scene
from adsl.scene_decode import SceneRejected
from adsl.textures import _split, texture_uv, textured_pieces


def _area(corners: np.ndarray) -> float:
    return float(
        0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1).sum()
    )


def halves(h: int = 8, w: int = 16) -> np.ndarray:
    """Left half red, right half blue, a green stripe along the top row: orientation is visible."""
    img = np.zeros((h, w, 3), np.uint8)
    img[:, : w // 2] = (230, 20, 20)
    img[:, w // 2 :] = (20, 20, 230)
    img[0] = (20, 230, 20)
    return img


def pieces_of(asset):
    part = evaluate(asset).parts[0]
    return part, *textured_pieces(part.vertices, part.faces, part.textures)


# -- UVs and projections --------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    w=st.floats(0.05, 1.0),
    h=st.floats(0.05, 1.0),
    fw=st.floats(0.1, 0.9),
    fh=st.floats(0.1, 0.9),
    side=st.sampled_from(["-y", "+y", "+x", "-x", "+z", "-z"]),
)
def test_a_decal_covers_exactly_its_rectangle_inside_the_unit_square(w, h, fw, fh, side):
    box = Cube((w, h, (w + h) / 2))
    extent = {"x": (h, (w + h) / 2), "y": (w, (w + h) / 2), "z": (w, h)}[side[1]]
    size = (fw * extent[0], fh * extent[1])
    part, (base, _), pieces = pieces_of(decal(box, halves(), side=side, size=size))
    ((_, corners, normals, uv),) = pieces
    assert uv.min() >= -1e-9 and uv.max() <= 1 + 1e-9
    assert _area(corners) == pytest.approx(size[0] * size[1], rel=1e-6)
    # clipping loses and adds nothing: the pieces tile the part's surface
    assert _area(corners) + _area(base) == pytest.approx(_area(part.vertices[part.faces]), rel=1e-9)
    outward = {"x": 0, "y": 1, "z": 2}[side[1]]
    assert np.allclose(normals[..., outward], 1.0 if side[0] == "+" else -1.0)


def test_a_decal_reads_the_right_way_round_from_outside():
    """u grows to the viewer's right and v upward on every side."""
    for side, right, up in (
        ("-y", (1, 0, 0), (0, 0, 1)),
        ("+x", (0, 1, 0), (0, 0, 1)),
        ("+y", (-1, 0, 0), (0, 0, 1)),
        ("+z", (1, 0, 0), (0, 1, 0)),
    ):
        _, _, pieces = pieces_of(decal(Cube((1, 1, 1)), halves(), side=side))
        texture = pieces[0][0]
        points = np.array([[(0, 0, 0), right, up]], dtype=float) * 0.1
        uv = texture_uv(texture, points, np.zeros((1, 3)))[0]
        assert uv[1, 0] > uv[0, 0] and uv[1, 1] == pytest.approx(uv[0, 1]), side
        assert uv[2, 1] > uv[0, 1] and uv[2, 0] == pytest.approx(uv[0, 0]), side


@settings(max_examples=25, deadline=None)
@given(angles=st.tuples(*[st.floats(-180, 180)] * 3), shift=st.tuples(*[st.floats(-2, 2)] * 3))
def test_pictures_move_with_the_shape(angles, shift):
    """Set the picture, then move the shape: every corner keeps its UV."""
    shapes = {
        "decal": decal(Cube((0.4, 0.2, 0.3)), halves(), side="-y", size=(0.2, 0.1)),
        "around": decal(Cylinder(radius=0.1, height=0.3), halves(), side="around", size=(0.3, 0.1)),
        "box": set_texture(Cube((0.4, 0.2, 0.3)), "checker", tile=0.07),
    }
    for name, shape in shapes.items():
        moved = translate_shape(
            rotate_shape(rotate_shape(rotate_shape(shape, "x", angles[0]), "y", angles[1]), "z", angles[2]), shift
        )
        _, _, before = pieces_of(shape)
        _, _, after = pieces_of(moved)
        assert len(before) == len(after) == 1, name
        uv0, uv1 = before[0][3].reshape(-1, 2), after[0][3].reshape(-1, 2)
        assert len(uv0) == len(uv1), name
        # the same UVs, in the same order, up to rounding
        assert np.allclose(np.sort(uv0, axis=0), np.sort(uv1, axis=0), atol=1e-6), name
        assert _area(after[0][1]) == pytest.approx(_area(before[0][1]), rel=1e-6), name


@settings(max_examples=30, deadline=None)
@given(tile=st.floats(0.02, 0.5), size=st.tuples(*[st.floats(0.05, 1.0)] * 3))
def test_box_projection_keeps_the_picture_unstretched(tile, size):
    """Every face of a box maps one tile length to one unit of UV, on both axes."""
    _, (base, _), pieces = pieces_of(set_texture(Cube(size), "wood", tile=tile))
    _, corners, _, uv = pieces[0]
    assert not len(base)
    edges = corners[:, [1, 2, 0]] - corners
    duv = uv[:, [1, 2, 0]] - uv
    assert np.allclose(np.linalg.norm(duv, axis=2), np.linalg.norm(edges, axis=2) / tile, rtol=1e-6, atol=1e-9)


def test_a_label_wraps_once_round_without_a_seam_streak():
    _, _, pieces = pieces_of(decal(Cylinder(radius=0.05, height=0.2), "checker", side="around"))
    _, corners, normals, uv = pieces[0]
    span = uv[..., 0].max(axis=1) - uv[..., 0].min(axis=1)
    assert span.max() < 0.1, "a triangle across the seam would sample the whole picture"
    assert uv[..., 0].max() - uv[..., 0].min() == pytest.approx(1.0, abs=0.05)
    assert np.abs(normals[..., 2]).max() < 0.5, "the caps keep the part's colour"
    radius = np.hypot(corners[..., 0], corners[..., 1])
    assert np.allclose(radius[uv[..., 1] > 0.01], radius.max(), rtol=0.01)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=9, max_size=9), st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_cutting_triangles_keeps_their_area_and_sides(points, plane):
    tri = np.array(points, dtype=float).reshape(1, 3, 3)
    normal = np.array(plane) + (0.0, 0.0, 1e-3)
    s = tri[..., :] @ normal - 0.1
    inside, outside = _split(s, [tri])
    assert _area(inside[0]) + _area(outside[0]) == pytest.approx(_area(tri), rel=1e-7, abs=1e-12)
    assert (inside[0] @ normal - 0.1 >= -1e-9).all() and (outside[0] @ normal - 0.1 <= 1e-9).all()


def test_pictures_on_a_container_cover_the_solids_below_and_the_latest_is_on_top():
    shelf = Asset("shelf")
    shelf.attach_part("a", Cube((0.2, 0.2, 0.2), center=(-0.15, 0, 0.1)))
    shelf.attach_part("b", Cube((0.2, 0.2, 0.2), center=(0.15, 0, 0.1)))
    shelf = decal(set_texture(shelf, "wood"), halves(), side="-y")
    scene = evaluate(shelf)
    assert [len(p.textures) for p in scene.parts] == [2, 2]
    for part in scene.parts:
        (base, _), pieces = textured_pieces(part.vertices, part.faces, part.textures)
        assert not len(base)  # the wood covers whatever the decal leaves
        assert [t.decal for t, *_ in pieces] == [False, True]
        # the 2:1 picture fills the shelf's front 0.4 m wide: 0.15 m of each cube's 0.2 m
        assert _area(pieces[1][1]) == pytest.approx(0.15 * 0.2, rel=1e-6)


def test_a_decal_on_an_assembly_lies_over_its_parts_textures_and_the_nearest_texture_wins():
    crate = Asset("crate")
    crate.attach_part("slat", set_texture(Cube((0.5, 0.02, 0.16), center=(0, 0, 0.08)), "wood"))
    crate.attach_part("bolt", set_texture(Cube((0.02, 0.02, 0.02), center=(0.3, 0, 0.08)), "brushed_metal"))
    crate = decal(
        set_texture(crate, "checker"), picture("label", text="FRAGILE"), side="-y", size=0.3, material="paper"
    )
    for part in evaluate(crate).parts:
        (_, _), pieces = textured_pieces(part.vertices, part.faces, part.textures)
        kinds = [(t.decal, t.material) for t, *_ in pieces]
        if part.path == "slat":
            assert kinds == [(False, None), (True, "paper")]  # its own wood, the label over it
            assert _area(pieces[1][1]) > 0.3 * 0.05
        else:
            assert kinds == [(False, None)]  # the bolt: outside the label, its own brushed metal
            assert part.textures[-2].picture is picture("brushed_metal")


def test_a_decal_stays_off_far_walls_and_inner_walls():
    """Seen through a crate's gap, its back wall's inside faces the front too; a cup's inner
    wall is round as well: neither is the surface the decal is stuck on."""
    crate = Asset("crate")
    crate.attach_part("front", Cube((0.5, 0.02, 0.2), center=(0, -0.24, 0.1)))
    crate.attach_part("back", Cube((0.5, 0.02, 0.3), center=(0, 0.24, 0.15)))
    crate = decal(crate, "checker", side="-y", size=(0.4, 0.28), center=(0, 0, 0.15))
    covered = {}
    for part in evaluate(crate).parts:
        _, pieces = textured_pieces(part.vertices, part.faces, part.textures)
        covered[part.path] = sum(_area(c) for _, c, _, _ in pieces)
    assert covered["front"] == pytest.approx(0.4 * 0.19, rel=1e-6) and covered["back"] == 0  # z from 0.01
    cup = decal(Tube(outer_radius=0.04, inner_radius=0.037, height=0.1), "checker", side="around", size=(0.2, 0.05))
    _, _, pieces = pieces_of(cup)
    radius = np.hypot(pieces[0][1][..., 0], pieces[0][1][..., 1])
    assert radius.min() > 0.039, "only the outside of the cup"


# -- what a program may pass ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "words"),
    [
        (np.zeros((4, 4), np.uint8), "shape (4, 4)"),
        (np.zeros((4, 4, 2), np.uint8), "shape (4, 4, 2)"),
        (np.zeros((4, 4, 3), np.int32), "dtype int32"),
        (np.zeros((4, 4, 3), bool), "dtype bool"),
        (np.full((4, 4, 3), np.nan), "NaN"),
        (np.full((4, 4, 3), 2.0), "0..1"),
        (np.zeros((4, MAX_SIDE + 1, 3), np.uint8), f"1 to {MAX_SIDE}"),
        (np.zeros((0, 4, 3), np.uint8), f"1 to {MAX_SIDE}"),
        ([[1, 2, 3]], "numpy array"),
    ],
)
def test_bad_pictures_are_refused_by_name(value, words):
    with pytest.raises((DslArgumentError, DslTypeError)) as err:
        decal(Cube((1, 1, 1)), value)
    assert "decal: picture" in str(err.value) and words in str(err.value)


def test_picture_names_and_options_are_checked():
    with pytest.raises(DslArgumentError, match="unknown picture 'wod'.*did you mean 'wood'"):
        picture("wod")
    with pytest.raises(DslArgumentError, match="needs text="):
        picture("label")
    with pytest.raises(DslArgumentError, match="projection must be one of"):
        set_texture(Cube((1, 1, 1)), "wood", projection="spherical")
    with pytest.raises(DslArgumentError, match="side must be a direction"):
        decal(Cube((1, 1, 1)), "wood", side="front")
    a = picture("label", text="Moby Dick", size=128)
    assert a.shape[1] == 128 and a.dtype == np.uint8 and not a.flags.writeable
    ink = (a[..., :3].astype(int).sum(axis=2) < 200).mean()
    assert 0.03 < ink < 0.5, "the words are drawn, in ink, on paper"
    assert np.array_equal(as_picture(np.ones((2, 3, 3))), np.full((2, 3, 4), 255))


# -- the scene file is hostile input -------------------------------------------------------------


def _textured_scene_bytes() -> bytes:
    return evaluate(decal(Cube((0.3, 0.02, 0.2)), halves())).to_bytes()


def _edit(data: bytes, header_change=None, files: dict | None = None) -> bytes:
    src = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for info in src.infolist():
            body = src.read(info.filename)
            if info.filename == "scene.json" and header_change:
                header = json.loads(body)
                header_change(header)
                body = json.dumps(header).encode()
            if files and info.filename in files:
                body = files.pop(info.filename)
            z.writestr(info.filename, body)
        for name, body in (files or {}).items():
            z.writestr(name, body)
    return out.getvalue()


def _texture(header) -> dict:
    return header["parts"][0]["textures"][0]


def test_a_textured_scene_round_trips():
    scene = Scene.from_bytes(_textured_scene_bytes())
    (texture,) = scene.parts[0].textures
    assert texture.decal and texture.projection == "planar" and texture.picture.shape == (8, 16, 4)
    assert not texture.picture.flags.writeable and not texture.frame.flags.writeable


@pytest.mark.parametrize(
    ("change", "files", "words"),
    [
        (lambda h: h.__setitem__("pictures", [[2000, 2000]]), None, "each side must be 1 to 1024"),
        (lambda h: h.__setitem__("pictures", [[8, 17]]), None, "should hold 544 bytes"),
        (lambda h: h.__setitem__("pictures", [[8, 16.5]]), None, "[height, width] in pixels"),
        (
            lambda h: h.__setitem__("pictures", [[1024, 1024]] * 9),
            {f"picture{k}.rgba": bytes(4 << 20) for k in range(9)},
            "more than the 33554432 allowed",
        ),
        (lambda h: h.__setitem__("pictures", [[1, 1]] * 65), None, "at most 64"),
        (lambda h: _texture(h).__setitem__("picture", 3), None, "not one of the scene's 1 pictures"),
        (lambda h: _texture(h).__setitem__("projection", "sphere"), None, "projection 'sphere' is not one of"),
        (lambda h: _texture(h).__setitem__("frame", [[0.0] * 4] * 3 + [[0, 0, 0, 1]]), None, "singular"),
        (lambda h: _texture(h)["frame"][0].__setitem__(0, float("nan")), None, "NaN"),
        (lambda h: _texture(h).__setitem__("decal", "yes"), None, "decal must be true or false"),
        (lambda h: _texture(h).__setitem__("turns", 1e9), None, "turns"),
        (lambda h: h["parts"][0].__setitem__("textures", [_texture(h)] * 17), None, "at most 16"),
    ],
)
def test_hostile_pictures_in_a_scene_file_are_refused(change, files, words):
    data = _edit(_textured_scene_bytes(), change, files)
    with pytest.raises(SceneRejected) as err:
        Scene.from_bytes(data)
    assert words in str(err.value)


# -- drawn and exported ------------------------------------------------------------------------------


@pytest.mark.slow
def test_the_render_shows_the_picture_the_right_way_round():
    from adsl.render import render_views

    board = decal(Cube((0.4, 0.02, 0.3), center=(0, 0, 0.15), color=(1, 1, 1)), halves(64, 128))
    img = render_views(board, views=1, size=256).images[0].astype(int)
    red = (img[..., 0] > 150) & (img[..., 2] < 90)
    blue = (img[..., 2] > 150) & (img[..., 0] < 90)
    green = (img[..., 1] > 150) & (img[..., 0] < 90)
    assert red.sum() > 500 and blue.sum() > 500, "both halves of the picture show"
    cols = np.arange(img.shape[1])
    assert cols[red.any(axis=0)].mean() < cols[blue.any(axis=0)].mean(), "red is on the left, as in the picture"
    rows = np.arange(img.shape[0])
    assert rows[green.any(axis=1)].mean() < rows[red.any(axis=1)].mean(), "the picture's top row is at the top"
    plain = render_views(Cube((0.4, 0.02, 0.3), center=(0, 0, 0.15)), views=1, size=256).images[0].astype(int)
    assert not ((plain[..., 0] > 150) & (plain[..., 2] < 90)).any()


@pytest.mark.slow
@pytest.mark.parametrize("width", [40, 33])
def test_a_decal_that_fills_its_face_exactly_shows_from_the_front(width):
    """A 4:3 picture on a 4:3 face: the cuts run through the face's corners (they
    used to leave zero-area slivers, and pyrender then drew the piece blank in the
    front view). 33 px rows are not 4-byte aligned as RGB."""
    from adsl.render import render_views

    pic = halves(round(width * 3 / 4), width)
    board = decal(Cube((0.8, 0.01, 0.6), center=(0, 0, 0.3), color=(1, 1, 1)), pic)
    img = render_views(board, views=1, size=160).images[0].astype(int)
    red = (img[..., 0] > 150) & (img[..., 2] < 90)
    blue = (img[..., 2] > 150) & (img[..., 0] < 90)
    assert red.sum() > 300 and blue.sum() > 300
    cols = np.arange(img.shape[1])
    assert cols[red.any(axis=0)].max() <= cols[blue.any(axis=0)].min() + 2, "the halves are not skewed"


def _textured_assets() -> dict[str, Asset]:
    rgba = np.zeros((16, 16, 4), np.uint8)
    rgba[4:12, 4:12] = (250, 200, 0, 255)  # a yellow square on a transparent ground
    lid = Asset("lid")
    lid.attach_part("screen", decal(Cube((0.3, 0.01, 0.2), center=(0, 0, 0.1), color=(0.05, 0.05, 0.05)), "screen"))
    laptop = Asset("laptop")
    laptop.attach_part("base", set_texture(Cube((0.3, 0.2, 0.02), center=(0, 0, 0.01)), "brushed_metal"))
    laptop.attach_part("lid", translate_shape(lid, (0, 0.1, 0.02)))
    laptop.revolute("lid", axis="x", origin=(0, 0.1, 0.02), limit=(-2.0, 0.0), initial=-0.3)
    return {
        "crate": set_texture(Cube((0.4, 0.4, 0.4), center=(0, 0, 0.2), material="wood"), "wood", tile=0.2),
        "can": decal(
            Cylinder(radius=0.033, height=0.12, color=(0.8, 0.1, 0.1), material="aluminium"),
            picture("label", text="Tomato Soup"),
            side="around",
            material="paper",
        ),
        "log": set_texture(Cylinder(radius=0.1, height=0.8), "wood", projection="cylindrical", tile=0.1),
        "sticker": decal(Sphere(radius=0.1, center=(0, 0, 0.1), color=(0.2, 0.6, 0.3)), rgba, side="-y", size=0.1),
        "glass": decal(Cube((0.3, 0.3, 0.01), center=(0, 0, 0.005), material="glass"), halves(), side="+z"),
        "laptop": laptop,
    }


@pytest.mark.slow
@needs(HAVE_VALIDATOR, "node or node_modules/gltf-validator missing (npm ci)")
def test_glbs_with_pictures_pass_the_khronos_validator(tmp_path):
    from adsl.export import export_glb, glb_bytes

    files = [export_glb(make, tmp_path / f"{name}.glb") for name, make in _textured_assets().items()]
    run = subprocess.run(["node", VALIDATE, *map(str, files)], capture_output=True, text=True, timeout=120)
    reports = [json.loads(line) for line in run.stdout.splitlines()]
    assert len(reports) == len(files), run.stderr
    for report in reports:
        assert report["errors"] == 0 and report["warnings"] == 0, report
    data = glb_bytes(_textured_assets()["can"])
    length = int.from_bytes(data[12:16], "little")
    doc = json.loads(data[20 : 20 + length])
    (prim_plain, prim_label) = doc["meshes"][0]["primitives"]
    assert "TEXCOORD_0" in prim_label["attributes"] and "TEXCOORD_0" not in prim_plain["attributes"]
    mat = doc["materials"][prim_label["material"]]["pbrMetallicRoughness"]
    assert mat["metallicFactor"] == 0.0 and mat["roughnessFactor"] == 0.9  # the label is paper
    plain = doc["materials"][prim_plain["material"]]["pbrMetallicRoughness"]
    assert plain["metallicFactor"] == 1.0 and plain["roughnessFactor"] == 0.3  # the can is aluminium
    assert doc["images"][0]["mimeType"] == "image/png" and doc["samplers"][0]["wrapS"] == 10497


def test_png_bytes_decode_to_the_same_pixels():
    from PIL import Image

    a = np.random.default_rng(1).integers(0, 256, (7, 13, 4), dtype=np.uint8)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(png_bytes(a)))), a)
    assert math.isfinite(len(png_bytes(a[..., :3])))


def test_the_viewer_manifest_carries_pieces_uvs_and_shared_pictures():
    from adsl_mcp.viewer.manifest import decode_array, viewer_manifest

    shelf = Asset("shelf")
    for k in range(3):
        shelf.attach_part(
            f"book_{k}",
            decal(Cube((0.03, 0.2, 0.25), center=(0.04 * k, 0, 0.125)), "checker", side="-y", material="paper"),
        )
    shelf.attach_part("board", set_texture(Cube((0.2, 0.2, 0.02), center=(0.04, 0, -0.01), material="steel"), "wood"))
    manifest = viewer_manifest(evaluate(shelf))
    assert len(manifest["pictures"]) == 2  # the books share one checker, the board has its wood
    assert all(p["src"].startswith("data:image/png;base64,") for p in manifest["pictures"])
    for part in manifest["parts"]:
        corners = len(decode_array(part["indices"], "<u4", 1))
        assert len(decode_array(part["uv"], "<f4", 2)) == corners == len(decode_array(part["normals"], "<f4", 3))
        assert sum(g["count"] for g in part["groups"]) == corners
        if part["path"].startswith("book"):
            assert [g["picture"] for g in part["groups"]] == [None, 0]
            assert part["groups"][1]["material"]["roughness"] == 0.9  # paper on the spine
        else:
            assert part["material"]["metalness"] == 1.0 and [g["picture"] for g in part["groups"]] == [1]


@pytest.mark.parametrize("name", ["wood", "brushed_metal", "fabric", "checker"])
def test_built_in_patterns_tile_without_a_seam(name):
    """Across the wrap (last column to first) the picture changes no more than between neighbours."""
    a = picture(name, size=128)[..., :3].astype(float)
    inside = np.abs(np.diff(a, axis=1)).mean(axis=(0, 2)).max()
    assert np.abs(a[:, -1] - a[:, 0]).mean() <= inside + 1e-9
    inside = np.abs(np.diff(a, axis=0)).mean(axis=(1, 2)).max()
    assert np.abs(a[-1] - a[0]).mean() <= inside + 1e-9


def test_mjcf_carries_the_pictures_and_mujoco_loads_them(tmp_path):
    """Each picture becomes a textured visual mesh (OBJ with vt, PNG, material); the
    physics is that of the plain asset."""
    import mujoco

    from adsl.export.mjcf import export_mjcf

    assets = _textured_assets()
    textured = mujoco.MjModel.from_xml_path(export_mjcf(assets["laptop"], tmp_path / "a" / "robot.xml"))
    plain = Asset("laptop")
    lid = Asset("lid")
    lid.attach_part("screen", Cube((0.3, 0.01, 0.2), center=(0, 0, 0.1), color=(0.05, 0.05, 0.05)))
    plain.attach_part("base", Cube((0.3, 0.2, 0.02), center=(0, 0, 0.01)))
    plain.attach_part("lid", translate_shape(lid, (0, 0.1, 0.02)))
    plain.revolute("lid", axis="x", origin=(0, 0.1, 0.02), limit=(-2.0, 0.0), initial=-0.3)
    reference = mujoco.MjModel.from_xml_path(export_mjcf(plain, tmp_path / "b" / "robot.xml"))
    assert textured.ntex == 2 and reference.ntex == 0  # brushed metal on the base, the screen on the lid
    assert np.allclose(textured.body_mass, reference.body_mass)
    coords = textured.mesh_texcoord
    assert len(coords) and coords.min() >= -1e-6 and coords[:, 1].max() <= 1 + 1e-6
    can = mujoco.MjModel.from_xml_path(export_mjcf(assets["can"], tmp_path / "c" / "robot.xml"))
    assert can.ntex == 1 and (tmp_path / "c" / "meshes" / "robot" / "Cylinder_picture_0.png").is_file()


def test_parts_sharing_a_picture_share_one_draw():
    """Six wooden crates are one textured node (one texture upload, one draw per pass);
    six different labels stay six."""
    from adsl.render._gl import load_pyrender
    from adsl.render._scene import part_nodes
    from adsl.render.views import _styles

    shop = Asset("shop")
    for i in range(6):
        shop.attach_part(f"crate{i}", set_texture(Cube((0.3, 0.3, 0.3), center=(0.4 * i, 0, 0.15)), "wood"))
        shop.attach_part(
            f"can{i}",
            decal(
                Cylinder(radius=0.05, height=0.15, center=(0.4 * i, 0.4, 0.075)),
                picture("label", text=f"Soup {i}"),
                side="around",
            ),
        )
    pyrender = load_pyrender()
    nodes = part_nodes(pyrender, _styles(evaluate(shop), [], (255, 255, 255)), merge_opaque=True)
    textured = [n for n, _ in nodes if n.mesh.primitives[0].texcoord_0 is not None]
    assert len(textured) == 7


def test_a_decal_that_misses_its_shape_is_reported():
    """The run reply says when a decal covers no face (here: centred far beside the board)."""
    from adsl_mcp.summaries import picture_lines

    shop = Asset("t")
    shop.attach_part("board", decal(Cube((0.4, 0.02, 0.3), center=(0, 0, 0.15)), "checker", center=(5, 0, 0.15)))
    shop.attach_part("crate", set_texture(Cube((0.3, 0.3, 0.3), center=(1, 0, 0.15)), "wood"))
    shop.attach_part("can", decal(Cylinder(radius=0.03, height=0.1, center=(2, 0, 0.05)), "checker", side="around"))
    lines = picture_lines(evaluate(shop))
    assert lines[0] == "pictures: shown on 2 of 3 parts that carry one"
    assert len(lines) == 2 and "covers no face of board" in lines[1] and "center=" in lines[1]
    assert picture_lines(evaluate(Cube((1, 1, 1)))) == []
