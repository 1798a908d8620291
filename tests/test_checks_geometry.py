"""Exact distances, overlap volumes, the broad phase, posing and caching."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from adsl.checks.geometry import Geometry, box_distance, geometry_of
from adsl.scene import JointSpec, Link, Part, Scene


def _box(center, extents):
    m = trimesh.creation.box(extents=extents)
    # (not apply_translation: trimesh skips moves below 1e-8 as "identity")
    return trimesh.Trimesh(m.vertices + np.asarray(center, dtype=float), m.faces, process=False)


def _rotated_box(center, extents, angle):
    m = _box((0, 0, 0), extents)
    m.apply_transform(trimesh.transformations.rotation_matrix(angle, (0, 0, 1)))
    m.apply_translation(center)
    return m


coords = st.floats(-2, 2, allow_nan=False)
sizes = st.floats(0.05, 1.5, allow_nan=False)
boxes = st.tuples(st.tuples(coords, coords, coords), st.tuples(sizes, sizes, sizes))


def _analytic(b1, b2):
    (c1, e1), (c2, e2) = b1, b2
    lo1, hi1 = np.subtract(c1, np.divide(e1, 2)), np.add(c1, np.divide(e1, 2))
    lo2, hi2 = np.subtract(c2, np.divide(e2, 2)), np.add(c2, np.divide(e2, 2))
    ext = np.minimum(hi1, hi2) - np.maximum(lo1, lo2)
    vol = float(np.prod(ext)) if (ext > 0).all() else 0.0
    gap = np.maximum(0, np.maximum(lo1 - hi2, lo2 - hi1))
    return vol, float(np.linalg.norm(gap))


@settings(max_examples=40, deadline=None)
@given(boxes, boxes)
def test_box_pairs_match_closed_form(b1, b2):
    geo = Geometry(Scene.from_meshes({"a": _box(*b1), "b": _box(*b2)}))
    vol, dist = _analytic(b1, b2)
    assert geo.overlap(0, 1)[0] == pytest.approx(vol, rel=1e-9, abs=1e-12)
    assert geo.distance(0, 1) == pytest.approx(dist, rel=1e-9, abs=1e-12)


@settings(max_examples=25, deadline=None)
@given(boxes, boxes, st.floats(0.05, 1.5))
def test_mesh_path_agrees_with_closed_form(b1, b2, angle):
    # Rotating both boxes by the same angle about z keeps their overlap
    # volume and distance, but forces the manifold3d / coal code path.
    rot = trimesh.transformations.rotation_matrix(angle, (0, 0, 1))
    meshes = {}
    for name, (c, e) in (("a", b1), ("b", b2)):
        m = _box(c, e)
        m.apply_transform(rot)
        meshes[name] = m
    geo = Geometry(Scene.from_meshes(meshes))
    assert not geo.is_box.any()
    vol, dist = _analytic(b1, b2)
    assert geo.overlap(0, 1)[0] == pytest.approx(vol, rel=1e-6, abs=1e-9)
    if vol == 0:  # (for nested boxes the surface distance is not the box gap)
        assert geo.distance(0, 1) == pytest.approx(dist, rel=1e-6, abs=1e-7)


def test_containment_has_the_full_volume_and_depth():
    geo = Geometry(Scene.from_meshes({"big": _rotated_box((0, 0, 0), (2, 2, 2), 0.3),
                                      "gem": _rotated_box((0, 0, 0), (0.5, 0.5, 0.5), 0.7)}))  # fmt: skip
    vol, depth = geo.overlap(0, 1)
    assert vol == pytest.approx(0.125, rel=1e-9)
    # depth is the mean thickness along the world axis where the overlap is thinnest:
    # the gem (0.5 thick along z) turned 0.7 rad about z is 0.125 / 0.352 thick along y
    assert depth == pytest.approx(0.125 / (0.5 * 0.5 * (np.cos(0.7) + np.sin(0.7))), rel=1e-6)
    assert geo.distance(0, 1) > 0.3  # surfaces are apart: only the volume sees it
    assert geo.touching(0, 1, 1e-3)


def test_sphere_on_slab_within_tessellation_deviation():
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.5)
    sphere.apply_transform(trimesh.transformations.rotation_matrix(0.7, (1, 1, 0)))
    deviation = 0.5 - float(np.linalg.norm(sphere.triangles_center, axis=1).min())
    sphere.apply_translation((0, 0, 0.6))  # true bottom on z = 0.1
    part = Part("ball", "base", sphere.vertices, sphere.faces, deviation=deviation,
                bounds=np.array([[-0.5, -0.5, 0.1], [0.5, 0.5, 1.1]]))  # fmt: skip
    slab = _box((0, 0, 0.05), (2, 2, 0.1))
    scene = Scene("S", (part, Part("slab", "base", slab.vertices, slab.faces)))
    geo = Geometry(scene)
    d = geo.distance(0, 1)
    assert 0 < d <= deviation
    assert geo.touching(0, 1, 1e-6)  # tolerance grows by the deviation
    assert len(geo.components(1e-6)) == 1


@settings(max_examples=30, deadline=None)
@given(st.lists(boxes, min_size=2, max_size=12), st.floats(0, 0.3))
def test_sweep_finds_exactly_the_brute_force_pairs(items, margin):
    geo = Geometry(Scene.from_meshes({f"p{i}": _box(*b) for i, b in enumerate(items)}))
    lo, hi = geo.bounds[:, 0] - margin, geo.bounds[:, 1] + margin
    brute = {(i, j) for i in range(geo.n) for j in range(i + 1, geo.n) if ((lo[i] <= hi[j]) & (lo[j] <= hi[i])).all()}
    assert set(geo.near_pairs(range(geo.n), margin=margin)) == brute
    half = list(range(0, geo.n, 2))
    other = [i for i in range(geo.n) if i not in half]
    cross = {p for p in brute if (p[0] in half) != (p[1] in half)}
    assert set(geo.near_pairs(half, other, margin=margin)) == cross


@settings(max_examples=20, deadline=None)
@given(boxes, boxes, st.tuples(coords, coords, coords))
def test_group_distance_is_translation_invariant_and_exact(b1, b2, shift):
    meshes = {"a": _rotated_box(*b1, 0.4), "b": _rotated_box(*b2, 1.1)}
    geo = Geometry(Scene.from_meshes(meshes))
    for m in meshes.values():
        m.apply_translation(shift)
    moved = Geometry(Scene.from_meshes(meshes))
    d1, _ = geo.group_distance([0], [1])
    d2, _ = moved.group_distance([0], [1])
    assert d1 == pytest.approx(d2, abs=1e-7)
    assert d1 >= float(box_distance(geo.bounds[0], geo.bounds[1])) - 1e-9


def _hinged():
    base = _box((0, 0, 0.25), (1, 1, 0.5))
    lid = _box((0, 0, 0.55), (1, 1, 0.1))
    origin = np.eye(4)
    origin[:3, 3] = (0, 0.5, 0.5)
    return Scene(
        "Box",
        (Part("base", "base", base.vertices, base.faces), Part("lid", "lid", lid.vertices, lid.faces)),
        links=(Link("base", ""), Link("lid", "lid", "lid")),
        joints=(JointSpec("lid", "revolute", "base", "lid", origin, (1, 0, 0), (0.0, 2.0)),),
    )


@pytest.mark.parametrize("q", [-0.4, 0.3, 1.0, 2.0])
def test_posed_view_matches_a_fresh_posed_scene(q):
    scene = _hinged()
    posed = geometry_of(scene).at({"lid": q})
    fresh = Geometry(scene.posed({"lid": q}))
    assert posed.overlap(0, 1)[0] == pytest.approx(fresh.overlap(0, 1)[0], rel=1e-9, abs=1e-12)
    assert posed.distance(0, 1) == pytest.approx(fresh.distance(0, 1), abs=1e-9)
    np.testing.assert_allclose(posed.bounds, fresh.bounds, atol=1e-12)
    # right-handed about +x at the back top edge: positive values swing the
    # lid (which extends toward -y) down into the base, negative ones open it
    assert (posed.overlap(0, 1)[0] > 0.01) == (q > 0)


def test_geometry_is_cached_per_scene_and_pose():
    scene = _hinged()
    geo = geometry_of(scene)
    assert geometry_of(scene) is geo
    assert geo.at({"lid": 0.5}) is geo.at({"lid": 0.5})
    geo.at({"lid": 0.5}).overlap(0, 1)
    geo.at({"lid": 1.5}).overlap(0, 1)
    first = geo._manifolds[1]
    geo.at({"lid": 1.0}).overlap(0, 1)
    assert geo._manifolds[1] is first  # solids are built once, poses only transform them
    other = _hinged()
    assert geometry_of(other) is not geo


def test_tolerance_default_is_a_thousandth_of_the_diagonal():
    geo = Geometry(Scene.from_meshes({"a": _box((0, 0, 0), (3, 4, 12))}))
    assert geo.tol == pytest.approx(0.013)
    tiny = Geometry(Scene.from_meshes({"a": _box((0, 0, 0), (1e-5, 1e-5, 1e-5))}))
    assert tiny.tol == 1e-6


def test_centroids_and_volumes():
    geo = Geometry(Scene.from_meshes({"a": _rotated_box((1, 2, 3), (1, 2, 3), 0.5)}))
    assert geo.volumes[0] == pytest.approx(6.0)
    np.testing.assert_allclose(geo.centroids[0], (1, 2, 3), atol=1e-12)
    assert math.isfinite(geo.tol)


def test_cache_does_not_keep_scenes_alive():
    import gc
    import weakref

    from adsl.checks import check_constraints
    from adsl.checks.geometry import _CACHE

    scene = _hinged()
    check_constraints(scene, [{"kind": "joint_clearance", "name": "lid"}])
    assert scene in _CACHE
    alive = weakref.ref(scene)
    del scene
    gc.collect()
    assert alive() is None
