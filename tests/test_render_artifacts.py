"""Render artefacts of thin shells (shadow acne on an opaque vase, sorting streaks on a glass) and the lighting:
a glass casts a partial shadow, no face is left black."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from adsl import Asset, Cube, Cylinder, Sphere, revolve, spline_points
from adsl.evaluate import evaluate
from adsl.render import render_views


def _shell(outline, wall, **look):
    asset = Asset("vessel")
    asset.attach_part("shell", revolve(spline_points(outline), wall=wall, **look))
    return evaluate(asset)


def test_thin_opaque_shell_shows_no_shadow_acne():
    # A 3 mm vase wall lit near grazing on its neck: acne is a speckle of
    # pixel-sized light/dark flips; a smooth shading gradient has none.
    scene = _shell(
        [(0, 0), (0.06, 0.01), (0.08, 0.08), (0.03, 0.2), (0.025, 0.25), (0.04, 0.28)], 0.003, color=(0.2, 0.4, 0.7)
    )
    kw = dict(views=1, size=768)
    shaded = np.asarray(render_views(scene, **kw).images[0])[..., :3].astype(float).mean(axis=2)
    parts = render_views(scene, mode="parts", **kw)
    mask = (np.asarray(parts.images[0])[..., :3] == np.asarray(parts.legend["shell"], np.uint8)).all(axis=2)
    mask = ndimage.binary_erosion(mask, iterations=4)  # not the silhouette
    assert mask.sum() > 20_000
    speckle = (np.abs(ndimage.laplace(shaded))[mask] > 6).mean()
    assert speckle < 0.01  # pyrender's own shadow camera gave 2.8 %; the fitted one 0.4 %


@pytest.mark.slow
def test_glass_bowl_looks_the_same_from_every_side():
    # A revolved glass seen from 8 azimuths around its axis, lights following
    # the camera: every view is the same picture unless the draw order of its
    # inner and outer walls changes with the view (streaks up to 27 grey levels before).
    scene = _shell(
        [(0, 0), (0.02, 0.004), (0.038, 0.03), (0.042, 0.07), (0.034, 0.11)],
        0.0015,
        color=(0.85, 0.92, 0.95),
        alpha=0.35,
        resolution=64,
    )  # 8-fold symmetric
    images = [np.asarray(i)[..., :3].astype(float) for i in render_views(scene, size=384).images]
    for k, image in enumerate(images[1:], 1):
        diff = np.abs(images[0] - image).max(axis=2)
        assert np.percentile(diff, 99.9) <= 3, f"view {k}"


def _floor_shadow(slab_alpha):
    """Mean grey of the floor in a raised slab's shadow (the slab's own pixels left out) when the
    slab is nearly invisible (alpha 0.02: no shadow), of alpha ``slab_alpha``, and opaque."""

    def grey(alpha, mode="shaded"):
        a = Asset("stand")
        a.attach_part("post", Cylinder(0.005, height=0.3, center=(0.3, 0.3, 0.15), color=(0.5, 0.5, 0.5)))
        a.attach_part("slab", Cube((0.3, 0.3, 0.01), center=(0, 0, 0.3), color=(0.85, 0.92, 0.95), alpha=alpha))
        return np.asarray(render_views(a, views=1, size=256, mode=mode).images[0])[..., :3].astype(float)

    none, glass, opaque = (grey(a).mean(axis=2) for a in (0.02, slab_alpha, None))
    shadow = (none - opaque > 12) & ~(grey(None, "parts") != 255).any(axis=2)
    assert shadow.sum() > 300
    return float(none[shadow].mean()), float(glass[shadow].mean()), float(opaque[shadow].mean())


@pytest.mark.slow
def test_glass_casts_a_partial_shadow():
    # before, a glass slab's shadow was as dark as an opaque one's (pyrender's shadow pass draws every mesh)
    open_floor, glass, opaque = _floor_shadow(0.3)
    depth = (open_floor - glass) / (open_floor - opaque)
    assert 0.15 < depth < 0.6, (open_floor, glass, opaque)


@pytest.mark.slow
def test_faces_the_lights_miss_are_lit_by_the_sky_and_the_floor():
    # the darkest 5 % of a grey ball (its shadowed underside) were 97 grey levels with the flat ambient
    a = Asset("ball")
    a.attach_part("ball", Sphere(0.1, center=(0, 0, 0.1), color=(0.6, 0.6, 0.6)))
    img = np.asarray(render_views(a, views=1, size=256).images[0])[..., :3].astype(float).mean(axis=2)
    inside = (np.asarray(render_views(a, views=1, size=256, mode="parts").images[0])[..., :3] != 255).any(axis=2)
    assert np.percentile(img[inside], 5) >= 100
