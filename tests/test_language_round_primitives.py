"""Torus, Capsule and Tube: construction and errors, exact bounds under any
affine transform, mesh accuracy and volume against closed forms, and the
part pipeline (booleans, layouts, checks, exports)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import adsl
from adsl import *
from adsl.evaluate import evaluate
from adsl.tessellation import local_tolerance

FAST = settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])

coords = st.floats(-3.0, 3.0)
points = st.tuples(coords, coords, coords)
directions = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(lambda v: math.hypot(*v) > 0.1)


def _frame(axis):
    u = np.asarray(axis, float) / np.linalg.norm(axis)
    e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    return u, e1, np.cross(u, e1)


def torus_surface(center, axis, big, small, n=400):
    """A dense (n*n, 3) grid on the true torus surface."""
    u, e1, e2 = _frame(axis)
    a, b = np.meshgrid(np.linspace(0, 2 * np.pi, n, endpoint=False), np.linspace(0, 2 * np.pi, n, endpoint=False))
    a, b = a.ravel(), b.ravel()
    ring = np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2
    return np.asarray(center) + (big + small * np.cos(b))[:, None] * ring + (small * np.sin(b))[:, None] * u


def capsule_surface(p0, p1, r, n=300):
    """Points on the true capsule's outline: its two end hemispheres and its side."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    u, e1, e2 = _frame(p1 - p0)
    a, b = (x.ravel() for x in np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi / 2, n)))
    ring = np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2
    cap = np.cos(b)[:, None] * ring
    t = np.linspace(0, 1, n).repeat(n)[: len(a)]
    side = p0 + r * u + t[:, None] * (p1 - p0 - 2 * r * u) + r * ring
    return np.vstack(
        [p0 + r * u + r * (cap - np.sin(b)[:, None] * u), p1 - r * u + r * (cap + np.sin(b)[:, None] * u), side]
    )


def moved(pts, m):
    return pts @ m[:3, :3].T + m[:3, 3]


@st.composite
def affine(draw):
    m = rotation_matrix(draw(directions), draw(st.floats(-180, 180)), center=draw(points))
    if draw(st.booleans()):
        m = m @ scaling_matrix(tuple(draw(st.floats(0.3, 2.5)) for _ in range(3)), center=draw(points))
    return np.asarray(m)


def _close(a, b, atol):
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=0, atol=atol)


# -- construction and validation ---------------------------------------------------
def test_public_in_both_spellings_and_the_two_placements_agree():
    for name in ("Torus", "Capsule", "Tube"):
        assert getattr(adsl, name) is getattr(adsl, name.lower()) and name in adsl.__all__
    ring = Torus(0.3, 0.05, (1, 2, 3), axis="x", color=(0.9, 0.2, 0.1), alpha=0.5)
    _close(shape_aabb(ring), [[0.95, 1.65, 2.65], [1.05, 2.35, 3.35]], 1e-12)
    part = evaluate(ring).parts[0]
    assert part.kind == "torus" and part.color == (0.9, 0.2, 0.1) and part.alpha == 0.5
    pill = Capsule(0.1, height=0.6, center=(0, 0, 0.3))
    _close(shape_aabb(pill), shape_aabb(Capsule(0.1, (0, 0, 0), (0, 0, 0.6))), 1e-12)
    _close(shape_aabb(pill), shape_aabb(Cylinder(0.1, height=0.6, center=(0, 0, 0.3))), 1e-12)  # same room
    pipe = Tube(0.1, 0.08, (0, 0, 0), (1, 0, 0))
    _close(shape_aabb(pipe), [[0, -0.1, -0.1], [1, 0.1, 0.1]], 1e-12)
    _close(shape_aabb(Tube(0.1, 0.08, height=1, axis="x", center=(0.5, 0, 0))), shape_aabb(pipe), 1e-12)
    assert repr(Tube(0.2, 0.1, height=1)) == "Tube(p0=(0, 0, -0.5), p1=(0, 0, 0.5), outer_radius=0.2, inner_radius=0.1)"
    # a capsule as long as it is wide is a ball
    ball = trimesh.Trimesh(*(lambda p: (p.vertices, p.faces))(evaluate(Capsule(0.2, height=0.4)).parts[0]))
    assert ball.is_watertight and ball.volume == pytest.approx(4 / 3 * math.pi * 0.008, rel=0.01)


@pytest.mark.parametrize("call, error, text", [
    ("Torus(0.1, 0.2)", ValueError, r"Torus: minor_radius must be < major_radius .*got minor_radius=0\.2 "
                                    r"with major_radius=0\.1.*Tube\("),
    ("Torus(0.1, 0.1)", ValueError, r"Torus: minor_radius must be < major_radius"),
    ("Torus(-1, 0.1)", ValueError, r"Torus: major_radius must be > 0, got -1"),
    ("Torus(1, 0)", ValueError, r"Torus: minor_radius must be > 0, got 0"),
    ("Torus(1, float('inf'))", ValueError, r"Torus: minor_radius must be finite"),
    ("Torus(1, 0.1, axis='up')", ValueError, r"Torus: axis .*did you mean '\+z'"),
    ("Torus(1, 0.1, center=(0, 0))", ValueError, r"Torus: center must be 3 numbers"),
    ("Capsule(0.1, height=0.1)", ValueError, r"Capsule: the length from tip to tip \(0\.1\) must be >= 2 \* radius "
                                             r"= 0\.2 .*Sphere\(radius\)"),
    ("Capsule(0, height=1)", ValueError, r"Capsule: radius must be > 0, got 0"),
    ("Capsule(0.1)", TypeError, r"Capsule: give the cap centres p0 and p1, or height="),
    ("Capsule(0.1, (0, 0, 0), (0, 0, 0))", ValueError, r"Capsule: p0 and p1 must differ"),
    ("Tube(0.1, 0.1, height=1)", ValueError, r"Tube: inner_radius must be < outer_radius, got inner_radius=0\.1"),
    ("Tube(0.1, 0.2, height=1)", ValueError, r"Tube: inner_radius must be < outer_radius, .*wall thickness"),
    ("Tube(0.1, 0, height=1)", ValueError, r"Tube: inner_radius must be > 0, got 0; a solid rod is Cylinder"),
    ("Tube(0.1, -0.05, height=1)", ValueError, r"Tube: inner_radius must be >= 0, got -0\.05"),
    ("Tube('thick', 0.05, height=1)", TypeError, r"Tube: outer_radius must be a number, got 'thick'"),
    ("Tube(0.1, 0.05, height=0)", ValueError, r"Tube: height must be > 0, got 0"),
    ("Tube(0.1, 0.05, height=1, color=(0, 0, 300))", ValueError, r"Tube: color .*divide 0-255"),
])  # fmt: skip
def test_bad_arguments_are_named_with_the_fix(call, error, text):
    with pytest.raises(error, match=text):
        eval(call, vars(adsl))


# -- exact bounds under any affine transform ---------------------------------------
def torus_at(center, axis, big, small):
    u, e1, e2 = _frame(axis)

    def at(a, b):
        ring = np.cos(a)[:, None] * e1 + np.sin(a)[:, None] * e2
        return np.asarray(center) + (big + small * np.cos(b))[:, None] * ring + (small * np.sin(b))[:, None] * u

    return at


def sphere_at(center, r, pole=(0.36, 0.48, 0.8)):
    pole, e1, e2 = _frame(pole)

    def at(a, b):
        return np.asarray(center) + r * (
            np.outer(np.cos(b) * np.cos(a), e1) + np.outer(np.cos(b) * np.sin(a), e2) + np.outer(np.sin(b), pole)
        )

    return at


def sphere_charts(center, r):
    """A sphere as two latitude-longitude charts with perpendicular poles. Near a
    chart's pole the longitude hardly moves the point, so a grid search there can
    settle off the extreme (by ~1e-4 for a sphere under a shear); every extreme
    is at least 45 degrees from one of the two poles, where its chart is well
    conditioned. The poles are off the axes, where extremes would sit on them."""
    return [sphere_at(center, r, (0.36, 0.48, 0.8)), sphere_at(center, r, (0.8, -0.6, 0.0))]


def extent(surfaces, m, d):
    """(min, max) of ``x . d`` over the true surfaces (parametric ``(a, b) ->
    points``, moved by ``m``): a coarse grid, then two finer grids around the
    best cell (spacing ~1e-6 rad at the end)."""
    out = []
    for sign in (-1.0, 1.0):
        best = -np.inf
        for at in surfaces:
            ca, cb, width = 0.0, 0.0, np.pi
            for _ in range(4):
                a, b = (
                    x.ravel()
                    for x in np.meshgrid(ca + np.linspace(-width, width, 61), cb + np.linspace(-width, width, 61))
                )
                f = sign * (moved(at(a, b), m) @ d)
                k = int(f.argmax())
                ca, cb, width = a[k], b[k], width / 20
            best = max(best, f[k])
        out.append(sign * best)
    return out[0], out[1]


def _assert_bounds_exact(shape, surfaces, m, along):
    lo, hi = shape_aabb(shape)
    scale = max(1.0, float(np.abs([lo, hi]).max()))
    for k, axis in enumerate(np.eye(3)):
        sampled = extent(surfaces, m, axis)
        assert abs(lo[k] - sampled[0]) < 1e-9 * scale and abs(hi[k] - sampled[1]) < 1e-9 * scale
    d = np.asarray(along) / np.linalg.norm(along)
    np.testing.assert_allclose(shape_bounds_along(shape, d), extent(surfaces, m, d), rtol=0, atol=1e-9 * scale)


@pytest.mark.slow
@FAST
@given(affine(), st.floats(0.2, 1.5), st.floats(0.05, 0.9), directions, directions)
def test_torus_bounds_are_exact_under_random_transforms(m, big, ratio, axis, along):
    small = big * ratio
    shape = transform_shape(Torus(big, small, (0.1, -0.2, 0.3), axis=axis), m)
    _assert_bounds_exact(shape, [torus_at((0.1, -0.2, 0.3), axis, big, small)], m, along)


@pytest.mark.slow
@FAST
@given(affine(), st.floats(0.05, 0.5), st.floats(2.0, 6.0), points, directions, directions)
def test_capsule_bounds_are_exact_under_random_transforms(m, r, k, p0, axis, along):
    p0 = np.asarray(p0)
    u = np.asarray(axis) / np.linalg.norm(axis)
    shape = transform_shape(Capsule(r, p0, p0 + u * r * k), m)
    # a capsule is the hull of its two end balls
    _assert_bounds_exact(shape, [*sphere_charts(p0 + r * u, r), *sphere_charts(p0 + (k - 1) * r * u, r)], m, along)


@pytest.mark.slow
@FAST
@given(affine(), st.floats(0.05, 1.0), st.floats(0.05, 0.95), points, directions, st.floats(0.05, 2.0), directions)
def test_tube_bounds_are_exact_under_random_transforms(m, r, ratio, c, axis, h, along):
    u = np.asarray(axis) / np.linalg.norm(axis) * h
    p0, p1 = np.asarray(c) - u / 2, np.asarray(c) + u / 2
    shape = transform_shape(Tube(r, r * ratio, p0, p1), m)
    # a tube's extremes are on its outer rims: tori of minor radius 0
    rims = [torus_at(p0, u, r, 0.0), torus_at(p1, u, r, 0.0)]
    _assert_bounds_exact(shape, rims, m, along)


def test_supports_break_ties_at_the_middle_of_the_supporting_set():
    ring = Torus(1.0, 0.2, (0, 0, 1))
    _close(shape_support(ring, "+z"), [0, 0, 1.2], 1e-12)  # the whole top circle: its centre
    _close(shape_support(ring, "+x"), [1.2, 0, 1], 1e-12)
    pill = Capsule(0.1, (0, 0, 0), (0, 0, 1))
    _close(shape_support(pill, "+z"), [0, 0, 1], 1e-12)
    _close(shape_support(pill, "+x"), [0.1, 0, 0.5], 1e-12)  # the side line's middle
    _close(shape_support(Tube(0.3, 0.1, height=1), "-z"), [0, 0, -0.5], 1e-12)


# -- meshes: closed, on the surface, volumes against closed forms -------------------------
def _mesh(shape, tolerance=0.005):
    part = evaluate(shape, tolerance).parts[0]
    return part, trimesh.Trimesh(part.vertices, part.faces)


@pytest.mark.slow
@pytest.mark.parametrize("tolerance", [0.02, 0.004])
@pytest.mark.parametrize("big, small", [(1.0, 0.25), (0.5, 0.02), (0.3, 0.28)])
def test_torus_mesh_is_closed_within_the_tolerance_of_pappus_volume(big, small, tolerance):
    part, mesh = _mesh(Torus(big, small, axis=(1, 1, 0)), tolerance)
    assert mesh.is_watertight and mesh.is_winding_consistent
    exact = 2 * math.pi**2 * big * small**2
    rel = part.deviation / small
    assert exact * (1 - rel) ** 2 * (1 - 2 * rel) <= mesh.volume <= exact  # inscribed
    # half the chord error each for the tube's circle and the turn around the axis (counts clamped)
    allowed = local_tolerance(tolerance / 2, small) * small + local_tolerance(tolerance / 2, big + small) * (
        big + small
    )
    assert part.deviation <= allowed * (1 + 1e-9)
    # every vertex lies on the true surface, and the surface is within the deviation of the mesh
    u = np.array([1.0, 1.0, 0]) / math.sqrt(2)
    axial = part.vertices @ u
    radial = np.linalg.norm(part.vertices - np.outer(axial, u), axis=1)
    _close(np.hypot(radial - big, axial), np.full(len(axial), small), 1e-12)
    closest = trimesh.proximity.closest_point(mesh, torus_surface((0, 0, 0), u, big, small, 60))[1]
    assert closest.max() <= part.deviation * (1 + 1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("r, length", [(0.2, 1.0), (0.05, 0.1), (0.3, 2.0)])
def test_capsule_mesh_is_closed_and_has_the_closed_form_volume(r, length):
    part, mesh = _mesh(Capsule(r, height=length))
    assert mesh.is_watertight and mesh.is_winding_consistent
    exact = math.pi * r * r * (length - 2 * r) + 4 / 3 * math.pi * r**3
    assert exact * (1 - part.deviation / r) ** 3 <= mesh.volume <= exact
    assert part.deviation <= 2 * local_tolerance(0.005 / 2, r) * r * (1 + 1e-9)
    closest = trimesh.proximity.closest_point(mesh, capsule_surface((0, 0, -length / 2), (0, 0, length / 2), r, 50))[1]
    assert closest.max() <= part.deviation * (1 + 1e-6)


@pytest.mark.parametrize("outer, inner, h", [(0.3, 0.2, 0.5), (0.05, 0.045, 2.0), (1.0, 0.01, 0.1)])
def test_tube_mesh_is_a_closed_ring_with_the_annulus_volume(outer, inner, h):
    part, mesh = _mesh(Tube(outer, inner, height=h))
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.euler_number == 0  # one through hole
    n = len(np.unique(np.round(np.arctan2(part.vertices[:, 1], part.vertices[:, 0]), 9)))
    polygon = n / 2 * math.sin(2 * math.pi / n)  # area of the inscribed unit n-gon
    assert mesh.volume == pytest.approx(polygon * (outer**2 - inner**2) * h, rel=1e-9)
    assert math.pi * (outer**2 - inner**2) * h * (1 - part.deviation / outer) ** 2 <= mesh.volume
    assert part.deviation <= local_tolerance(0.005, outer) * outer * (1 + 1e-9)


# -- the part pipeline -----------------------------------------------------------------------
def cart() -> Asset:
    """A trolley: a tube frame, capsule handle and torus tyres on spinning wheels."""
    cart = Asset("Cart")
    deck = cart.attach_part("deck", Cube((0.6, 0.4, 0.04), center=(0, 0, 0.2)))
    for i, x in enumerate((-0.22, 0.22)):
        wheel = Asset(f"Wheel{i}")
        wheel.attach_part("tyre", Torus(0.08, 0.03, (x, 0.23, 0.11), axis="y", color=(0.1, 0.1, 0.1)))
        wheel.attach_part("hub", Cylinder(0.055, height=0.02, axis="y", center=(x, 0.23, 0.11)))
        cart.attach_part(f"wheel_{i}", wheel)
        cart.revolute(f"wheel_{i}", axis="+y", origin=(x, 0.23, 0.11), limit=None)
    post = align_anchors(Tube(0.015, 0.011, height=0.5), deck, "bottom", "top", offset=(-0.28, 0, 0))
    cart.attach_part("post", post)
    cart.attach_part("handle", Capsule(0.02, height=0.3, axis="y", center=shape_anchor(post, "top") - (0, 0, 0.02)))
    cart.attach_part(
        "grip",
        boolean_difference(
            Capsule(0.03, height=0.2, axis="x", center=(0.1, 0, 0.25)),
            Tube(0.04, 0.02, height=0.1, axis="x", center=(0.2, 0, 0.25)),
        ),
    )
    return cart


@pytest.mark.slow
def test_round_primitives_go_through_layouts_booleans_and_exports(tmp_path):
    asset = cart()
    scene = evaluate(asset)
    grip = trimesh.Trimesh(scene.part("grip").vertices, scene.part("grip").faces)
    assert scene.part("grip").kind == "boolean" and grip.is_watertight
    # stacking puts the tube's bottom rim exactly on the deck
    assert shape_min(asset["post"])[2] == pytest.approx(0.22, abs=1e-12)
    assert shape_max(asset["wheel_0"])[2] == pytest.approx(0.22, abs=1e-12)  # the tyre top meets the deck's bottom...
    assert shape_min(asset["wheel_0"])[2] == pytest.approx(0.0, abs=1e-12)  # ...and its bottom the floor
    row = stack_shapes(
        [Torus(0.1, 0.02), Capsule(0.05, height=0.3, axis="x"), Tube(0.1, 0.05, height=0.1)], axis="+x", gap=0.05
    )
    edges = [shape_min(p)[0] for p in row.parts.values()]
    assert edges == pytest.approx([-0.12, 0.17, 0.52], abs=1e-12)
    glb = trimesh.load(adsl.export_glb(asset, tmp_path / "cart.glb"))
    assert len(glb.geometry) == len(scene.parts)
    robot = ET.parse(adsl.export_urdf(asset, tmp_path / "urdf" / "cart.urdf")).getroot()
    assert sorted(j.get("type") for j in robot.findall("joint")) == ["continuous", "continuous"]
    assert export_manifest(asset)["children"]["post"]["primitives"][0]["type"] == "tube"
