"""adsl.render: orientation, framing, modes, poses and threading, checked on pixels."""

from __future__ import annotations

import asyncio
import io
import subprocess
import sys
import threading

import numpy as np
import pytest
import trimesh
from external_tools import missing_tool
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image

from adsl.render import RenderedViews, compose_grid, render_views, save_views, to_png, warm_up
from adsl.render.camera import frame_points, orbit_direction
from adsl.render.colors import HIGHLIGHT_RGB, id_palette
from adsl.render.views import match_parts
from adsl.scene import JointSpec, Link, Part, Scene

# slow: renders
pytestmark = pytest.mark.slow

SIZE = 128
ROOT = str(__import__("pathlib").Path(__file__).resolve().parents[1])
WHITE = np.array([255, 255, 255], dtype=np.uint8)


@pytest.fixture(scope="module", autouse=True)
def egl_driver():
    """Skip (fail in CI) where no EGL driver can render, with the packages that provide one."""
    from adsl.render import RenderUnavailable

    tiny = Scene(
        "probe",
        (
            Part(
                "p",
                "base",
                np.eye(3, dtype=float).tolist() + [[0, 0, 0]],
                np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]),
            ),
        ),
    )
    try:
        render_views(tiny, views=1, size=16)
    except RenderUnavailable as exc:
        missing_tool(
            f"no EGL driver here ({str(exc)[:160]}); install Mesa's: "
            "sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgles2"
        )


def box(extents, center):
    return trimesh.creation.box(extents).apply_translation(center)


@pytest.fixture(scope="module")
def markers() -> Scene:
    """Grey block at the origin, a red cube on +x, a blue one on +y."""
    return Scene.from_meshes(
        {
            "block": box((0.4, 0.4, 0.4), (0, 0, 0.2)),
            "red": box((0.2, 0.2, 0.2), (0.6, 0, 0.1)),
            "blue": box((0.2, 0.2, 0.2), (0, 0.6, 0.1)),
        },
        colors={"block": (0.5, 0.5, 0.5), "red": (0.9, 0.1, 0.1), "blue": (0.1, 0.2, 0.9)},
    )


@pytest.fixture(scope="module")
def shaded(markers) -> RenderedViews:
    return render_views(markers, size=SIZE)


@pytest.fixture(scope="module")
def parts(markers) -> RenderedViews:
    return render_views(markers, size=SIZE, mode="parts")


def red_mask(image):
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return (r > 120) & (r > 2 * g) & (r > 2 * b)


def blue_mask(image):
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return (b > 120) & (b > 2 * r) & (b > 1.5 * g)


def mean_x(mask) -> float:
    assert mask.any(), "marker not visible"
    return float(np.nonzero(mask)[1].mean())


def colour_mask(image, rgb):
    return np.all(image == np.asarray(rgb, dtype=np.uint8), axis=-1)


# -- camera convention -----------------------------------------------------


def test_orbit_directions_follow_the_convention():
    assert np.allclose(orbit_direction(0, 0), [0, -1, 0])  # view 0 from -y
    assert np.allclose(orbit_direction(90, 0), [1, 0, 0])  # view 2 of 8 from +x
    assert np.allclose(orbit_direction(180, 0), [0, 1, 0])  # view 4 from +y
    assert orbit_direction(0, 30)[2] == pytest.approx(0.5)


def test_markers_appear_on_the_expected_side(shaded):
    centre = SIZE / 2
    assert mean_x(red_mask(shaded[0])) > centre + 10  # view 0: +x is right
    assert mean_x(blue_mask(shaded[2])) > centre + 10  # view 2: +y is right
    assert mean_x(red_mask(shaded[4])) < centre - 10  # view 4: +x is left
    assert mean_x(blue_mask(shaded[6])) < centre - 10  # view 6: +y is left


def test_every_view_frames_the_whole_asset(markers, shaded, parts):
    depth = render_views(markers, size=SIZE, mode="depth")
    for views in (shaded, parts, depth):
        assert len(views) == 8
        for image in views:
            assert image.shape == (SIZE, SIZE, 3) and image.dtype == np.uint8
            border = np.concatenate([image[0], image[-1], image[:, 0], image[:, -1]])
            assert (border == WHITE).all(), f"{views.mode}: something touches the border"
            assert (image != WHITE).any(axis=-1).mean() > 0.05  # and it is not tiny


@pytest.mark.parametrize("mode", ["shaded", "parts", "depth"])
def test_background_colour_fills_the_empty_pixels(markers, mode):
    views = render_views(markers, size=64, views=2, mode=mode, background=(0.0, 0.2, 0.4))
    corner = views[1][:4, :4].reshape(-1, 3)
    assert (corner == [0, 51, 102]).all()
    if views.legend:
        assert (0, 51, 102) not in views.legend.values()


def test_all_views_share_one_scale():
    # A ball seen from 8 sides covers the same pixels: one distance, one lens.
    ball = Scene.from_meshes({"b": trimesh.creation.icosphere(4, radius=0.5).apply_translation((0, 0, 0.5))})
    views = render_views(ball, size=SIZE, mode="parts")
    areas = [(im != WHITE).any(axis=-1).sum() for im in views]
    assert max(areas) - min(areas) <= 0.01 * max(areas)


@settings(max_examples=60, deadline=None)
@given(
    points=hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 40), st.just(3)),
        elements=st.floats(-50, 50, allow_nan=False, allow_subnormal=False),
    ),
    views=st.integers(1, 12),
    elevation=st.floats(-80, 80),
)
def test_framing_keeps_every_point_in_every_view(points, views, elevation):
    from adsl.render.camera import look_at, orbit_azimuths

    directions = np.array([orbit_direction(a, elevation) for a in orbit_azimuths(views)])
    framing = frame_points(points, directions)
    t = np.tan(framing.yfov / 2)
    for u in directions:
        pose = look_at(framing.center + framing.distance * u, framing.center)
        local = (points - pose[:3, 3]) @ pose[:3, :3]  # camera frame, looking down -z
        depth = -local[:, 2]
        assert (depth >= framing.znear - 1e-9).all() and (depth <= framing.zfar + 1e-9).all()
        assert (np.abs(local[:, :2]) <= t * depth[:, None] + 1e-6 * framing.radius).all()


# -- modes -----------------------------------------------------------------


def test_parts_mode_shows_exactly_part_colours(parts):
    legend = parts.legend
    assert set(legend) == {"block", "red", "blue"}
    assert len(set(legend.values())) == 3
    allowed = {tuple(c) for c in legend.values()} | {(255, 255, 255)}
    seen = set()
    for image in parts:
        colours = {tuple(c) for c in np.unique(image.reshape(-1, 3), axis=0)}
        assert colours <= allowed, f"unexpected colours {colours - allowed}"
        seen |= colours
    assert seen == allowed
    # The ID image agrees with the shaded one about where the red part is.
    assert mean_x(colour_mask(parts[0], legend["red"])) > SIZE / 2 + 10


def test_id_palette_is_distinct_and_avoids_the_background():
    colours = id_palette(300, avoid=[(255, 255, 255)])
    assert len(set(colours)) == 300
    assert all(np.linalg.norm(np.subtract(c, 255)) >= 60 and sum(c) > 0 for c in colours)


def test_depth_mode_matches_the_part_silhouettes(markers, parts):
    depth = render_views(markers, size=SIZE, mode="depth")
    assert depth.depths is not None and len(depth.depths) == 8
    for d, ids in zip(depth.depths, parts, strict=False):
        covered = (ids != WHITE).any(axis=-1)
        assert d.dtype == np.float32
        assert ((d > 0) != covered).mean() < 0.01
    # View 0 looks from -y: the red cube's front (y = -0.1) is farther than
    # the grey block's front (y = -0.2).
    d0 = depth.depths[0]
    red = colour_mask(parts[0], parts.legend["red"])
    block = colour_mask(parts[0], parts.legend["block"])
    assert np.median(d0[red]) > np.median(d0[block])


def test_highlight_recolours_only_the_chosen_part(markers, shaded, parts):
    lit = render_views(markers, size=SIZE, highlight="red")
    assert lit.highlighted == ("red",)
    strong = np.asarray(HIGHLIGHT_RGB) * 255
    for k in (0, 2, 4):
        image = lit[k].astype(int)
        red_here = colour_mask(parts[k], parts.legend["red"])
        others = colour_mask(parts[k], parts.legend["blue"]) | colour_mask(parts[k], parts.legend["block"])
        orange = (np.abs(image - strong).max(axis=-1) < 90) & (image[..., 0] > 150)
        grown = red_here.copy()  # allow anti-aliased edges
        for axis in (0, 1):
            grown |= np.roll(red_here, 1, axis) | np.roll(red_here, -1, axis)
        assert orange[red_here].mean() > 0.6, "highlighted part is not in the strong colour"
        assert not (orange & ~grown).any(), "strong colour leaked outside the part"
        # Everything else is ghosted: pale and grey, where it was saturated blue.
        saturation = image.max(axis=-1) - image.min(axis=-1)
        assert np.median(saturation[others & ~grown]) < 40
        assert np.median(image[others & ~grown].min(axis=-1)) > 150
    assert blue_mask(shaded[2]).sum() > 50 and blue_mask(lit[2]).sum() == 0


def test_highlight_selectors():
    scene = Scene.from_meshes(
        {f"table/leg_{i}": box((0.1, 0.1, 0.1), (i, 0, 0)) for i in range(1, 4)}
        | {"table/top": box((1, 1, 0.1), (0, 0, 1)), "lamp": box((0.1, 0.1, 0.1), (0, 0, 2))}
    )
    assert match_parts(scene, "table/leg_2") == ["table/leg_2"]
    assert match_parts(scene, "table/leg_*") == ["table/leg_1", "table/leg_2", "table/leg_3"]
    assert set(match_parts(scene, "table")) == {"table/leg_1", "table/leg_2", "table/leg_3", "table/top"}
    assert match_parts(scene, ["lamp", "table/top"]) == ["table/top", "lamp"]
    assert match_parts(scene, "**/leg_3") == ["table/leg_3"]
    with pytest.raises(ValueError, match=r"'table/leg_7' matches no part; closest paths: .*'table/leg_1'"):
        match_parts(scene, "table/leg_7")


def test_gizmo_draws_an_axis_triad_in_view_0(markers):
    views = render_views(markers, size=SIZE, gizmo=True)

    def green(im):
        r, g, b = (im[..., i].astype(int) for i in range(3))
        return (g > 100) & (g > 1.6 * r) & (g > 1.6 * b)

    assert green(views[0]).sum() > 3
    assert all(green(im).sum() == 0 for im in views.images[1:])


# -- poses -------------------------------------------------------------------


@pytest.fixture(scope="module")
def chest() -> Scene:
    """A box with a lid hinged along its back top edge (x axis)."""
    body = box((0.6, 0.4, 0.3), (0, 0, 0.15))
    lid = box((0.6, 0.4, 0.04), (0, 0, 0.32))
    hinge = np.eye(4)
    hinge[:3, 3] = (0, 0.2, 0.3)
    return Scene(
        label="Chest",
        parts=(
            Part("body", "base", body.vertices, body.faces, color=(0.5, 0.35, 0.2)),
            Part("lid", "lid", lid.vertices, lid.faces, color=(0.2, 0.5, 0.3)),
        ),
        links=(Link("base", ""), Link("lid", "lid", parent_joint="hinge")),
        joints=(JointSpec("hinge", "revolute", "base", "lid", hinge, (-1.0, 0, 0), limit=(0.0, 1.6)),),
    )


def test_joint_values_render_the_pose(chest):
    closed = render_views(chest, size=SIZE, views=4, mode="parts")
    opened = render_views(chest, size=SIZE, views=4, mode="parts", joint_values={"hinge": 1.2})
    lid = closed.legend["lid"]
    # Seen from the front, the opened lid stands up: its pixels reach higher.
    top_closed = np.nonzero(colour_mask(closed[0], lid))[0].min()
    top_opened = np.nonzero(colour_mask(opened[0], lid))[0].min()
    assert top_opened < top_closed - 5
    assert not np.array_equal(closed[0], opened[0])


def test_renders_are_deterministic(markers, shaded):
    again = render_views(markers, size=SIZE)
    assert all(np.array_equal(a, b) for a, b in zip(shaded, again, strict=False))


# -- threads -------------------------------------------------------------------


def test_any_thread_can_render(markers, shaded):
    results, errors = [], []

    def work():
        try:
            results.append(render_views(markers, size=SIZE, views=8))
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for views in results:
        assert all(np.array_equal(a, b) for a, b in zip(views, shaded, strict=False))

    async def from_event_loop():
        ticks = 0

        async def ticker():
            nonlocal ticks
            while True:
                ticks += 1
                await asyncio.sleep(0.001)

        task = asyncio.create_task(ticker())
        views = await asyncio.to_thread(render_views, markers, size=SIZE)
        task.cancel()
        return views, ticks

    views, ticks = asyncio.run(from_event_loop())
    assert np.array_equal(views[0], shaded[0])
    assert ticks > 3  # the event loop kept running during the render


FORK_SCRIPT = """
import os, sys, trimesh
from adsl.render import render_views
from adsl.scene import Scene
scene = Scene.from_meshes({"c": trimesh.creation.box((1, 1, 1))})
render_views(scene, size=32, views=1)
pid = os.fork()
if pid == 0:
    try:
        render_views(scene, size=32, views=1)
    except RuntimeError as exc:
        os._exit(0 if "forked from one holding a live OpenGL context" in str(exc) else 2)
    os._exit(3)
_, status = os.waitpid(pid, 0)
sys.exit(os.waitstatus_to_exitcode(status))
"""


def test_forked_child_refuses_to_render_instead_of_hanging():
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", FORK_SCRIPT],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr


def test_warm_up_prepares_every_mode(markers):
    assert warm_up(size=64) > 0
    assert render_views(markers, size=64, views=1)[0].shape == (64, 64, 3)


def test_importing_adsl_does_not_load_pyrender():
    code = "import adsl, adsl.render, sys; print('pyrender' in sys.modules, 'OpenGL' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.split() == ["False", "False"]


# -- bad input --------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"views": 0}, r"views must be in \[1, 64\], got 0"),
        ({"views": 2.5}, r"views must be an integer"),
        ({"size": -1}, r"size must be in \[16, 2048\], got -1"),
        ({"mode": "xray"}, r"mode must be one of shaded, parts, depth; got 'xray'"),
        ({"mode": "part"}, r"did you mean 'parts'"),
        ({"elevation": 95}, r"elevation must be a number of degrees in \[-89, 89\], got 95"),
        ({"background": "notacolour"}, r"unknown colour 'notacolour'"),
        ({"highlight": "rde"}, r"highlight 'rde' matches no part; closest paths: 'red'"),
        ({"highlight": "red", "mode": "parts"}, r"highlight needs mode='shaded'"),
        ({"joint_values": {"lid": 1.0}}, r"unknown joint 'lid'.*none \(the asset has no joints\)"),
        ({"gizmo": "yes"}, r"gizmo must be True or False"),
    ],
)
def test_bad_arguments_raise_clear_errors(markers, kwargs, message):
    with pytest.raises(ValueError, match=message):
        render_views(markers, **kwargs)


def test_bad_joint_values(chest):
    with pytest.raises(ValueError, match=r"unknown joint 'hinj'; did you mean 'hinge'"):
        render_views(chest, joint_values={"hinj": 0.5})
    with pytest.raises(ValueError, match=r"'hinge'\] = 3 rad is outside the joint's limit \[0, 1.6\]"):
        render_views(chest, joint_values={"hinge": 3.0})
    with pytest.raises(ValueError, match=r"must be a finite number"):
        render_views(chest, joint_values={"hinge": float("nan")})


def test_an_asset_renders_like_its_scene():
    from adsl.core import Asset, cube
    from adsl.evaluate import evaluate

    asset = Asset(label="Pair")
    asset.attach_part("left", cube((0.3, 0.3, 0.3), center=(-0.3, 0, 0.15), color=(0.9, 0.1, 0.1)))
    asset.attach_part("right", cube((0.3, 0.3, 0.6), center=(0.3, 0, 0.3), color=(0.1, 0.2, 0.9)))
    direct = render_views(asset, size=64, views=2, mode="parts")
    via_scene = render_views(evaluate(asset), size=64, views=2, mode="parts")
    assert set(direct.legend) == {"left", "right"}
    assert all(np.array_equal(a, b) for a, b in zip(direct, via_scene, strict=False))
    with pytest.raises(TypeError, match="expected an Asset or a Scene"):
        render_views("not an asset")


def test_empty_or_broken_scenes_are_refused():
    with pytest.raises(ValueError, match="has no geometry"):
        render_views(Scene(label="Nothing", parts=()))
    bad = box((1, 1, 1), (0, 0, 0))
    vertices = np.array(bad.vertices)
    vertices[0, 0] = np.nan
    scene = Scene(label="Bad", parts=(Part("blob", "base", vertices, bad.faces),))
    with pytest.raises(ValueError, match="part 'blob' has non-finite"):
        render_views(scene)


# -- grid and files ------------------------------------------------------------------


def test_captions_name_the_side_seen():
    from adsl.render.views import view_caption

    assert view_caption(0, 0.0, 15.0) == "view 0  front (-y)  az 0°  el 15°"
    assert view_caption(2, 90.0) == "view 2  right (+x)  az 90°"
    assert view_caption(1, 30.0) == "view 1  az 30°"


def test_compose_grid_layout_and_labels(shaded):
    grid = compose_grid(shaded)
    assert grid.shape == (2 * SIZE + 4, 4 * SIZE + 3 * 4, 3)
    plain = compose_grid(shaded, labels=False)
    assert np.array_equal(plain[:SIZE, :SIZE], shaded[0])
    tile = grid[:SIZE, :SIZE]
    assert (tile[:20] != shaded[0][:20]).any(axis=-1).sum() > 20  # caption drawn
    assert compose_grid(shaded.images, columns=8).shape == (SIZE, 8 * SIZE + 7 * 4, 3)
    with pytest.raises(ValueError, match="columns must be a positive integer"):
        compose_grid(shaded, columns=0)


def test_png_round_trip_and_save_views(shaded, tmp_path):
    data = to_png(shaded[3])
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(data))), shaded[3])
    paths = save_views(shaded, tmp_path)
    assert paths[-1] == str(tmp_path / "views.png")
    assert [p.rsplit("/", 1)[-1] for p in paths[:-1]] == [f"view_{k}.png" for k in range(8)]
    grid = np.asarray(Image.open(paths[-1]))
    assert grid.shape == (2 * SIZE + 4, 4 * SIZE + 12, 3)
    with pytest.raises(ValueError, match="expected an HxWx3 uint8 image"):
        to_png(np.zeros((4, 4), dtype=np.float32))


def test_profile_solids_render_in_their_colour():
    """A lathed vase and a swept handle reach the picture (adsl/profile_solids.py, adsl/lofts.py)."""
    from adsl import Circle, revolve, spline_points, sweep

    vase = revolve(
        spline_points([(0, 0), (0.05, 0), (0.08, 0.06), (0.04, 0.2), (0.05, 0.25)]), wall=0.004, color=(0.1, 0.2, 0.9)
    )
    ring = sweep(Circle(0.01), [(0.1, 0, 0.1), (0.2, 0, 0.1), (0.2, 0, 0.2)], color=(0.9, 0.1, 0.1))
    from adsl import Asset

    scene = Asset("Vase")
    scene.attach_part("vase", vase)
    scene.attach_part("handle", ring)
    image = np.asarray(render_views(scene, views=1, size=96).images[0]).astype(int)
    assert (image[..., 2] > image[..., 0] + 60).sum() > 100  # blue vase
    assert (image[..., 0] > image[..., 2] + 60).sum() > 10  # red handle
