"""adsl.render: the floor is z = 0, so floating and sinking show in the pixels."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from adsl.render import render_views
from adsl.render._scene import ground_for, split_at_height
from adsl.scene import Scene

# slow: renders
pytestmark = pytest.mark.slow

SIZE = 128
WHITE = np.array([255, 255, 255], dtype=np.uint8)


def cube_at(bottom: float, edge: float = 0.4) -> Scene:
    """A red cube whose lowest face is at z = ``bottom``."""
    mesh = trimesh.creation.box((edge, edge, edge)).apply_translation((0, 0, bottom + edge / 2))
    return Scene.from_meshes({"cube": mesh}, colors={"cube": (0.8, 0.3, 0.2)})


def red(image):
    r, g, b = (image[..., i].astype(int) for i in range(3))
    return (r > 120) & (r > 2 * g) & (r > 2 * b)


def shadow(image):
    """Floor in the key light's shadow: neutral grey, darker than the lit floor (~210)."""
    channels = image.astype(int)
    neutral = channels.max(axis=-1) - channels.min(axis=-1) <= 6
    return neutral & (channels[..., 0] < 200) & (channels[..., 0] > 120)


def grown(mask, pixels: int):
    out = mask.copy()
    for _ in range(pixels):
        step = out.copy()
        for axis in (0, 1):
            step |= np.roll(out, 1, axis) | np.roll(out, -1, axis)
        out = step
    return out


def silhouette(scene: Scene, view: int = 0):
    """The asset's own pixels: parts mode has no floor and the same framing."""
    ids = render_views(scene, size=SIZE, views=8, mode="parts")[view]
    return (ids != WHITE).any(axis=-1)


@pytest.fixture(scope="module")
def grounded():
    return render_views(cube_at(0.0), size=SIZE)


def test_a_grounded_cube_touches_its_shadow(grounded):
    for k in (0, 2):
        cube, dark = red(grounded[k]), shadow(grounded[k])
        assert dark.sum() > 20, f"view {k}: no shadow on the floor"
        assert (grown(cube, 2) & dark).any(), f"view {k}: the shadow does not touch the cube"


def test_a_floating_cube_shows_a_gap_above_its_shadow(grounded):
    views = render_views(cube_at(0.3), size=SIZE)
    for k in (0, 2):
        cube, dark = red(views[k]), shadow(views[k])
        assert dark.sum() > 20, f"view {k}: the shadow left the floor"
        assert not (grown(cube, 3) & dark).any(), f"view {k}: the shadow touches a floating cube"
    # Straight down from the cube's middle in the front view: cube, then
    # pixels that are neither cube nor shadow (the gap), then the shadow.
    image = views[0]
    column = SIZE // 2
    cube_rows = np.nonzero(red(image)[:, column])[0]
    shadow_rows = np.nonzero(shadow(image)[:, column])[0]
    assert len(cube_rows) and len(shadow_rows)
    gap = image[cube_rows.max() + 1 : shadow_rows.min(), column]
    assert len(gap) >= 4 and not red(gap[None]).any()
    # The floor stays whole in the picture for a gap this small.
    border = np.concatenate([image[0], image[-1], image[:, 0], image[:, -1]])
    assert (border == WHITE).all()


def test_a_sunk_cube_shows_its_buried_part_differently(grounded):
    sunk_scene = cube_at(-0.2)  # half of it under z = 0
    sunk = render_views(sunk_scene, size=SIZE)
    for k in (0, 2):
        for views, scene, buried in ((grounded, cube_at(0.0), False), (sunk, sunk_scene, True)):
            body = silhouette(scene, k)
            rows = np.nonzero(body.any(axis=1))[0]
            top, bottom = rows.min(), rows.max()
            quarter = (bottom - top) // 4
            upper = red(views[k])[top : top + quarter][body[top : top + quarter]]
            lower = red(views[k])[bottom - quarter : bottom + 1][body[bottom - quarter : bottom + 1]]
            assert upper.mean() > 0.9, f"view {k}: the top of the cube lost its colour"
            if buried:
                assert lower.mean() < 0.05, f"view {k}: the buried part looks like the rest"
            else:
                assert lower.mean() > 0.9, f"view {k}: a grounded cube's foot looks buried"


def test_a_wall_cabinet_keeps_its_size_when_the_floor_is_far_below():
    size_of = {}
    for bottom in (0.0, 1.4):
        cabinet = Scene.from_meshes(
            {"cabinet": trimesh.creation.box((0.8, 0.35, 0.7)).apply_translation((0, 0, bottom + 0.35))}
        )
        size_of[bottom] = int(np.ptp(np.nonzero(silhouette(cabinet).any(axis=1))[0]))
        assert ground_for(cabinet).in_view == (bottom == 0.0)
    # A view reaching down to the floor would keep 37% of the cabinet's
    # height; the view stops short of it and keeps more.
    assert size_of[1.4] >= 0.55 * size_of[0.0]


def test_floor_renders_are_deterministic():
    for bottom in (0.3, -0.2):
        first = render_views(cube_at(bottom), size=64, views=3)
        again = render_views(cube_at(bottom), size=64, views=3)
        assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=False))


def test_the_floor_sits_at_zero_and_turns_see_through_only_when_pierced():
    for bottom, see_through in ((0.0, False), (0.3, False), (-0.2, True), (-1e-9, False)):
        ground = ground_for(cube_at(bottom))
        assert ground.z == pytest.approx(0.0, abs=1e-3) and ground.z <= 0.0
        assert ground.see_through is see_through, bottom


def _area(tri):
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


@settings(max_examples=60, deadline=None)
@given(
    tri=hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 12), st.just(3), st.just(3)),
        elements=st.floats(-2, 2, allow_nan=False, allow_subnormal=False),
    ),
    z=st.floats(-1, 1),
)
def test_split_at_height_keeps_area_winding_and_sides(tri, z):
    tri = tri.astype(np.float32)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    pieces, piece_normals, below = split_at_height(tri, normals, float(z))
    assert len(pieces) == len(piece_normals) == len(below)
    assert _area(pieces).sum() == pytest.approx(_area(tri).sum(), rel=1e-3, abs=1e-4)
    tol = 1e-5 * (1 + abs(z))
    assert (pieces[below][:, :, 2] <= z + tol).all()
    assert (pieces[~below][:, :, 2] >= z - tol).all()
    # Every piece keeps the facing of the triangle it was cut from.
    piece_cross = np.cross(pieces[:, 1] - pieces[:, 0], pieces[:, 2] - pieces[:, 0])
    facing = np.einsum("ij,ij->i", piece_cross, piece_normals)
    assert (facing >= -1e-4).all()
