"""Cone (a frustum with two end radii): construction, exact bounds, mesh
accuracy, placement and the part pipeline (booleans, checks, exports)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import adsl
import adsl.core
from adsl import *
from adsl.checks import default_checks
from adsl.evaluate import evaluate
from adsl.tessellation import local_tolerance

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

coords = st.floats(-3.0, 3.0)
points = st.tuples(coords, coords, coords)
directions = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(lambda v: math.hypot(*v) > 0.1)
# one end may come to a point; the other is a real disc
radii = st.tuples(st.floats(0.05, 1.0), st.one_of(st.just(0.0), st.floats(0.0, 1.0))).flatmap(
    lambda rr: st.sampled_from([rr, rr[::-1]])
)


class Placed:
    """A cone with everything needed to rebuild its true surface: end centres,
    end radii and the affine matrix applied to it afterwards."""

    def __init__(self, r0, r1, p0, p1, matrix):
        self.r0, self.r1 = r0, r1
        self.p0, self.p1 = np.asarray(p0, float), np.asarray(p1, float)
        self.matrix = np.asarray(matrix, float)
        self.shape = transform_shape(Cone(r0, r1, p0, p1), matrix)

    def frame(self):
        u = self.p1 - self.p0
        axis = u / np.linalg.norm(u)
        e1 = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
        e1 /= np.linalg.norm(e1)
        return axis, e1, np.cross(axis, e1)

    def surface(self, t, angle, rho=1.0):
        """World points at axial fraction ``t``, ``angle`` and fraction ``rho`` of the local radius."""
        _, e1, e2 = self.frame()
        t, angle, rho = np.broadcast_arrays(t, angle, rho)
        r = (self.r0 + (self.r1 - self.r0) * t) * rho
        local = (
            self.p0
            + t[:, None] * (self.p1 - self.p0)
            + r[:, None] * (np.cos(angle)[:, None] * e1 + np.sin(angle)[:, None] * e2)
        )
        return local @ self.matrix[:3, :3].T + self.matrix[:3, 3]

    def rim_extent(self, d, n=2048):
        """(min, max) of ``x . d`` over both rims: a dense sampling of each rim,
        resampled as densely around its coarse extremes (angle step ~1e-6)."""
        values = []
        for t in (0.0, 1.0):
            coarse = np.linspace(0, 2 * np.pi, n, endpoint=False)
            f = self.surface(np.full(n, t), coarse) @ d
            for k in (f.argmin(), f.argmax()):
                fine = coarse[k] + np.linspace(-1, 1, n) * 2 * np.pi / n
                values.append(self.surface(np.full(n, t), fine) @ d)
        values = np.concatenate(values)
        return values.min(), values.max()


@st.composite
def placed_cones(draw):
    r0, r1 = draw(radii)
    c = np.array(draw(points))
    u = np.array(draw(directions))
    h = draw(st.floats(0.05, 2.0))
    u = u / np.linalg.norm(u) * h
    m = rotation_matrix(draw(directions), draw(st.floats(-180, 180)), center=draw(points))
    if draw(st.booleans()):
        m = m @ scaling_matrix(tuple(draw(st.floats(0.3, 2.5)) for _ in range(3)), center=draw(points))
    return Placed(r0, r1, c - u / 2, c + u / 2, m)


def frustum_volume(r0, r1, h):
    return math.pi * h / 3 * (r0 * r0 + r0 * r1 + r1 * r1)


def distance_to_mesh(points, triangles):
    """Distance from each point to the nearest of ``(k, 3, 3)`` triangles: to
    the plane where the foot falls inside, else to the nearest edge (so the
    zero-area triangles at an apex do no harm)."""
    p = points[:, None, :]
    a, b, c = (triangles[None, :, i] for i in range(3))
    best = np.full(len(points), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        e = v - u
        t = np.clip(np.einsum("mkj,mkj->mk", p - u, e) / np.maximum(np.einsum("mkj,mkj->mk", e, e), 1e-300), 0, 1)
        best = np.minimum(best, np.linalg.norm(p - u - t[..., None] * e, axis=2).min(axis=1))
    n = np.cross(b - a, c - a)
    length = np.linalg.norm(n, axis=2, keepdims=True)
    n = n / np.where(length > 0, length, 1.0)
    height = np.einsum("mkj,mkj->mk", p - a, n)
    foot = p - height[..., None] * n
    inside = (length[..., 0] > 0) & np.all(
        [np.einsum("mkj,mkj->mk", np.cross(v - u, foot - u), n) >= 0 for u, v in ((a, b), (b, c), (c, a))], axis=0
    )
    plane = np.where(inside, np.abs(height), np.inf).min(axis=1)
    return np.minimum(best, plane)


def _close(a, b, rel=1e-9):
    scale = max(1.0, float(np.abs(b).max()))
    np.testing.assert_allclose(a, b, rtol=0, atol=rel * scale)


# -- construction and validation ---------------------------------------------------
def test_cone_is_public_in_both_spellings_and_both_forms_agree():
    assert adsl.Cone is adsl.core.Cone is adsl.cone and "Cone" in adsl.__all__ and "cone" in adsl.core.__all__
    by_height = Cone(0.1, 0.04, height=0.3, center=(1, 2, 0.15), color=(0.9, 0.8, 0.5), alpha=0.5)
    by_ends = Cone(0.1, 0.04, (1, 2, 0), (1, 2, 0.3))
    assert by_height.kind == "cone" and by_height.label == "Cone"
    _close(np.array(shape_aabb(by_height)), np.array([[0.9, 1.9, 0.0], [1.1, 2.1, 0.3]]), 1e-12)
    _close(np.array(shape_aabb(by_ends)), np.array(shape_aabb(by_height)), 1e-12)
    part = evaluate(by_height).parts[0]
    assert part.kind == "cone" and part.color == (0.9, 0.8, 0.5) and part.alpha == 0.5
    # radius_bottom sits at p0, the start of the axis: a downward axis puts it on top
    flipped = Cone(0.1, 0.0, height=0.3, axis="-z")
    _close(shape_support(flipped, "-z"), np.array([0, 0, -0.15]), 1e-12)  # the point is at the bottom
    assert repr(Cone(0.1, 0, height=1)) == "Cone(p0=(0, 0, -0.5), p1=(0, 0, 0.5), radius_bottom=0.1, radius_top=0)"


@pytest.mark.parametrize("call, error, text", [
    ("Cone(-0.1, 0.05, height=1)", ValueError, r"Cone: radius_bottom must be >= 0, got -0\.1"),
    ("Cone(0.1, -2, height=1)", ValueError, r"Cone: radius_top must be >= 0, got -2"),
    ("Cone(0, 0, height=1)", ValueError, r"radius_bottom and radius_top are both 0 .*at least one radius > 0"),
    ("Cone(0.1, float('nan'), height=1)", ValueError, r"Cone: radius_top must be finite, got nan"),
    ("Cone('wide', 0, height=1)", TypeError, r"Cone: radius_bottom must be a number, got 'wide'"),
    ("Cone(0.1, 0, height=0)", ValueError, r"Cone: height must be > 0, got 0"),
    ("Cone(0.1, 0, (0, 0, 1), (0, 0, 1))", ValueError, r"Cone: p0 and p1 must differ \(zero-length cone\)"),
    ("Cone(0.1, 0, (0, 0, 0))", TypeError, r"Cone: p0 and p1 must be given together"),
    ("Cone(0.1, 0, (0, 0, 0), (0, 0, 1), height=1)", TypeError, r"Cone: give either p0/p1 or height"),
    ("Cone(0.1, 0)", TypeError, r"Cone: give the cap centres p0 and p1, or height="),
    ("Cone(0.1, 0, height=1, axis='up')", ValueError, r"Cone: axis"),
    ("Cone(0.1, 0, height=1, color=(2, 0, 0))", ValueError, r"Cone: color"),
])  # fmt: skip
def test_cone_rejects_bad_arguments_by_name(call, error, text):
    with pytest.raises(error, match=text):
        eval(call, vars(adsl))


# -- exact geometry ------------------------------------------------------------------
@pytest.mark.slow
@FAST
@given(placed_cones(), directions)
def test_cone_exact_bounds_equal_the_bounds_of_its_rims(cone, direction):
    lo, hi = shape_aabb(cone.shape)
    sampled = np.array([cone.rim_extent(axis) for axis in np.eye(3)]).T
    _close(lo, sampled[0])
    _close(hi, sampled[1])
    assert np.all(lo <= sampled[0] + 1e-12) and np.all(hi >= sampled[1] - 1e-12)  # samples lie inside
    d = np.asarray(direction) / np.linalg.norm(direction)
    _close(np.array(shape_bounds_along(cone.shape, direction)), np.array(cone.rim_extent(d)))


def test_cone_support_ties_are_the_middle_of_the_supporting_set():
    cone = Cone(1.0, 0.0, height=1.0, center=(0, 0, 0.5))
    _close(shape_support(cone, "+z"), np.array([0, 0, 1.0]), 1e-12)  # the apex
    _close(shape_support(cone, "-z"), np.array([0, 0, 0.0]), 1e-12)  # the middle of the base
    # perpendicular to the slant: the whole generator line supports, its middle is reported
    _close(shape_support(cone, (1, 0, 1)), np.array([0.5, 0, 0.5]), 1e-12)
    frustum = Cone(0.5, 0.5, height=2.0)  # equal radii: the same solid as a cylinder
    for d in ("+x", (1, 1, 0), (0, 1, 3), "-z"):
        _close(shape_support(frustum, d), shape_support(Cylinder(0.5, height=2.0), d), 1e-12)


@pytest.mark.slow
@FAST
@given(placed_cones(), st.sampled_from([0.02, 0.005, 0.001]))
def test_cone_mesh_lies_on_the_surface_within_the_tolerance(cone, tolerance):
    part = evaluate(cone.shape, tolerance).parts[0]
    stretch = np.linalg.norm(cone.matrix[:3, :3], 2)
    radius = max(cone.r0, cone.r1) * stretch  # the chord error, in the clamped segment counts' reach
    assert part.deviation <= local_tolerance(tolerance, radius) * radius * (1 + 1e-9)
    # every vertex is a point of the true solid's boundary (rim, cap or apex)
    back = (part.vertices - cone.matrix[:3, 3]) @ np.linalg.inv(cone.matrix[:3, :3]).T - cone.p0
    axis, _, _ = cone.frame()
    h = np.linalg.norm(cone.p1 - cone.p0)
    t = back @ axis / h
    rho = np.linalg.norm(back - np.outer(t * h, axis), axis=1)
    r = cone.r0 + (cone.r1 - cone.r0) * t
    eps = 1e-9 * max(1.0, h, cone.r0, cone.r1)
    assert np.all((t > -eps) & (t < 1 + eps)) and np.all(rho <= r + eps)
    assert np.all((np.abs(rho - r) < eps) | (np.abs(t) < eps) | (np.abs(t - 1) < eps))
    # and the true surface (side, rims, caps) is nowhere farther than the deviation from the mesh
    rng = np.random.default_rng(0)
    n = 150
    t_side, angle = rng.uniform(0, 1, n), rng.uniform(0, 2 * np.pi, n)
    samples = np.vstack(
        [
            cone.surface(t_side, angle),
            cone.surface(np.round(t_side), angle),
            cone.surface(np.round(t_side), angle, rng.uniform(0, 1, n)),
        ]
    )
    assert distance_to_mesh(samples, part.vertices[part.faces]).max() <= part.deviation * (1 + 1e-6) + 1e-12


@pytest.mark.parametrize("r0, r1", [(0.3, 0.0), (0.0, 0.3), (0.3, 0.1), (0.2, 0.2)])
def test_cone_mesh_is_a_closed_solid_with_the_frustum_volume(r0, r1):
    tolerance = 0.005
    part = evaluate(Cone(r0, r1, height=0.5), tolerance).parts[0]
    mesh = trimesh.Trimesh(part.vertices, part.faces)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    exact = frustum_volume(r0, r1, 0.5)
    assert exact * (1 - tolerance) ** 2 <= mesh.volume <= exact  # inscribed, within the tolerance


# -- placement -----------------------------------------------------------------------
@pytest.mark.slow
@FAST
@given(placed_cones())
def test_cone_stacked_on_a_box_touches_it(cone):
    box = Cube((0.6, 0.4, 0.1), center=(0.2, -0.1, 0.75))
    placed = align_anchors(cone.shape, box, "bottom", "top")
    assert abs(shape_min(placed)[2] - shape_max(box)[2]) < 1e-9
    assert abs(shape_support(placed, "-z")[2] - shape_max(box)[2]) < 1e-9
    # and the true solid (its sampled rims, moved the same way) reaches the top, neither above nor into it
    lift = shape_center(placed)[2] - shape_center(cone.shape)[2]
    assert abs(cone.rim_extent(np.array([0, 0, 1.0]))[0] + lift - shape_max(box)[2]) < 1e-9
    _close(shape_center(placed)[:2], shape_center(box)[:2])
    pile = stack_shapes([box, cone.shape], axis="+z")
    assert abs(shape_support(pile.part_1, "-z")[2] - shape_max(box)[2]) < 1e-9


def test_point_down_cone_on_a_box_stands_on_its_apex():
    table = Cube((1.0, 0.6, 0.05), center=(0, 0, 0.7))
    spike = align_anchors(Cone(0.0, 0.1, height=0.2), table, "bottom", "top", offset=(0.3, 0, 0))
    _close(shape_support(spike, "-z"), np.array([0.3, 0, 0.725]), 1e-12)
    ring = radial_shapes([Cone(0.02, 0.0, height=0.05) for _ in range(6)], radius=0.2, center=(0, 0, 1))
    for part in ring.parts.values():
        assert abs(np.linalg.norm(shape_center(part)[:2]) - 0.2) < 1e-12


# -- the part pipeline ---------------------------------------------------------------------
def lamp() -> Asset:
    """A desk lamp with a hollow conical shade on a tilting arm."""
    lamp = Asset("Lamp")
    foot = lamp.attach_part("foot", Cylinder(0.08, height=0.02, center=(0, 0, 0.01)))
    pole = lamp.attach_part("pole", align_anchors(Cylinder(0.01, height=0.4), foot, "bottom", "top"))
    outer = align_anchors(Cone(0.12, 0.04, height=0.15, color=(0.9, 0.8, 0.5)), pole, "top", "top")
    inner = Cone(0.11, 0.03, height=0.15, center=shape_center(outer) - (0, 0, 0.01))
    lamp.attach_part("shade", boolean_difference(outer, inner))
    lamp.revolute("shade", axis="+y", origin=shape_anchor(pole, "top"), limit=(-0.5, 0.5))
    return lamp


@pytest.mark.slow
def test_cone_goes_through_booleans_checks_and_exports(tmp_path):
    asset = lamp()
    scene = evaluate(asset)
    shade = scene.part("shade")
    mesh = trimesh.Trimesh(shade.vertices, shade.faces)
    assert shade.kind == "boolean" and mesh.is_watertight
    outer = frustum_volume(0.12, 0.04, 0.15)
    # the cutter sinks 0.01 below the shade, so it removes its own part from z = 0 to 0.14
    shell = outer - frustum_volume(0.11 - 0.08 / 0.15 * 0.01, 0.03, 0.14)
    assert abs(mesh.volume - shell) < 0.02 * outer
    report = default_checks(asset)
    failed = [v.id for v in report.verdicts if not v.passed and v.severity == "error"]
    assert not failed, report
    glb = trimesh.load(adsl.export_glb(asset, tmp_path / "lamp.glb"))
    assert len(glb.geometry) == 3
    robot = ET.parse(adsl.export_urdf(asset, tmp_path / "urdf" / "lamp.urdf")).getroot()
    assert [link.get("name") for link in robot.findall("link")] == ["Lamp", "shade"]
    assert export_manifest(asset)["children"]["pole"]["primitives"][0]["type"] == "cylinder"


@pytest.mark.parametrize("radii", [(1e-320, 0.5), (0.5, 5e-324), (1e-12, 0.3)])
def test_a_vanishingly_small_radius_is_an_apex_not_an_empty_mesh(radii):
    # manifold3d refuses a subnormal radius and returns nothing; the cone must still be a solid.
    part = evaluate(Cone(*radii, height=1.0)).parts[0]
    assert len(part.faces) > 0
    assert frustum_volume(*radii, 1.0) == pytest.approx(trimesh.Trimesh(part.vertices, part.faces).volume, rel=0.02)
