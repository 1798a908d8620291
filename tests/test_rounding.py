"""Rounded, blended, smoothed and deformed solids (adsl/rounding.py, adsl/deform.py) and
lettering (adsl/text.py): closed forms, invariants under random inputs, and the errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adsl import *
from adsl.errors import DslArgumentError
from adsl.evaluate import evaluate
from adsl.meshes import manifold_from_mesh

SETTINGS = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def solid(shape, tolerance=0.005):
    parts = evaluate(shape, tolerance).parts
    assert len(parts) == 1
    man = manifold_from_mesh(parts[0].vertices, parts[0].faces)
    assert man.status().name == "NoError"  # closed and consistently oriented
    return parts[0], man


def volume(shape, tolerance=0.005) -> float:
    return solid(shape, tolerance)[1].volume()


def mesh_box(shape) -> np.ndarray:
    v = solid(shape)[0].vertices
    return np.stack([v.min(axis=0), v.max(axis=0)])


sizes = st.tuples(*[st.floats(0.05, 1.0)] * 3)
angles = st.tuples(*[st.floats(-180, 180)] * 3)


# -- round_edges -------------------------------------------------------------------------------
@SETTINGS
@given(size=sizes, frac=st.floats(0.05, 0.45))
def test_round_edges_of_a_box_is_the_rounded_cube(size, frac):
    r = frac * min(size)
    rounded = round_edges(Cube(size), r)
    assert volume(rounded) == pytest.approx(volume(RoundedCube(size, r)), rel=1e-9)
    assert np.allclose(np.stack(shape_aabb(rounded)), [np.negative(size) / 2, np.array(size) / 2], atol=1e-12)


@pytest.mark.slow
@SETTINGS
@given(euler=angles, frac=st.floats(0.05, 0.4))
def test_round_edges_bounds_are_exact_under_rotation(euler, frac):
    base = extrude(Polygon([(0, 0), (0.3, 0), (0.3, 0.1), (0.1, 0.1), (0.1, 0.3), (0, 0.3)]), 0.08)
    r = frac * 0.08
    turned = rotate_shape(round_edges(base, r), euler=euler)
    assert np.allclose(
        np.stack(shape_aabb(turned)), mesh_box(turned), rtol=0, atol=1e-9
    )  # 1 nm: rounding of the rotated vertices
    # rounding then turning is turning then rounding
    assert volume(round_edges(rotate_shape(base, euler=euler), r)) == pytest.approx(volume(turned), rel=1e-6)


def test_round_edges_keeps_flat_faces_and_removes_only_edge_material():
    bar = Cube((0.4, 0.2, 0.1))
    rounded = round_edges(bar, 0.02)
    v = volume(rounded)
    r = 0.02
    a, b, c = 0.4 - 2 * r, 0.2 - 2 * r, 0.1 - 2 * r  # the inner box, grown by a ball
    exact = a * b * c + 2 * r * (a * b + b * c + a * c) + math.pi * r * r * (a + b + c) + 4 / 3 * math.pi * r**3
    assert v == pytest.approx(exact, rel=5e-3)
    assert shape_support(rounded, "+z")[2] == pytest.approx(0.05, abs=1e-12)


def test_round_edges_of_cylinders_cones_revolves_and_convex_solids():
    cyl = Cylinder(0.1, height=0.2)
    r = 0.02
    # Pappus: each rim loses the spandrel between a square corner and its quarter circle,
    # area (1 - pi/4) r^2 with its centroid (10 - 3 pi) / (3 (4 - pi)) r in from the corner
    spandrel = (1 - math.pi / 4) * r * r
    removed = 2 * 2 * math.pi * (0.1 - (10 - 3 * math.pi) / (3 * (4 - math.pi)) * r) * spandrel
    assert volume(round_edges(cyl, r)) == pytest.approx(volume(cyl) - removed, rel=2e-3)
    cone = Cone(0.1, 0.04, height=0.2)
    assert volume(cone) > volume(round_edges(cone, 0.01)) > 0.97 * volume(cone)
    cup = revolve([(0, 0), (0.05, 0), (0.05, 0.08), (0.045, 0.08), (0.045, 0.005), (0, 0.005)])
    assert 0.9 * volume(cup) < volume(round_edges(cup, 0.002)) < volume(cup)
    gem = hull(Sphere(0.02), Cube(0.05, center=(0.04, 0, 0)))
    assert volume(round_edges(gem, 0.005)) < volume(gem)
    ball = Sphere(0.1)
    assert volume(round_edges(ball, 0.01)) == pytest.approx(volume(ball))


def test_round_edges_refuses_what_it_cannot_round_exactly():
    with pytest.raises(DslArgumentError, match="radius=0.06 is too large"):
        round_edges(Cube((1, 1, 0.1)), 0.06)
    with pytest.raises(DslArgumentError, match="scaled unevenly"):
        round_edges(scale_shape(Cylinder(0.1, height=0.2), (2, 1, 1)), 0.01)
    with pytest.raises(DslArgumentError, match="round the pieces before combining"):
        round_edges(boolean_difference(Cube(1), Sphere(0.6, center=(0.5, 0.5, 0.5))), 0.01)
    with pytest.raises(DslArgumentError, match="radius must be > 0"):
        round_edges(Cube(1), 0)


# -- fillet and blend -----------------------------------------------------------------------------
def test_fillet_fills_the_inside_corner_by_the_closed_form():
    h, r = 0.05, 0.04
    bracket = extrude(Polygon([(0, 0), (1, 0), (1, 0.3), (0.3, 0.3), (0.3, 1), (0, 1)]), h)
    added = volume(fillet(bracket, r)) - volume(bracket)
    assert added == pytest.approx((1 - math.pi / 4) * r * r * h, rel=0.02)


@pytest.mark.slow
@SETTINGS
@given(offset=st.floats(0.0, 0.05), tilt=st.floats(0, 60), r=st.floats(0.01, 0.03))
def test_blend_is_closed_contains_both_inputs_and_fills_the_seam(offset, tilt, r):
    body = Sphere(0.1)
    end = (0.2 * math.cos(math.radians(tilt)), offset, 0.2 * math.sin(math.radians(tilt)))
    spout = Cylinder(0.02, (0.0, offset, 0.0), end)
    _, blended = solid(blend(body, spout, radius=r))
    _, union = solid(boolean_union(body, spout))
    assert blended.volume() > union.volume()  # the fillet adds material
    assert (union - blended).volume() <= 1e-9 * union.volume()  # nothing of either input is lost
    bound = np.asarray(blended.bounding_box())
    ub = np.asarray(union.bounding_box())
    assert np.all(bound[:3] >= ub[:3] - r) and np.all(bound[3:] <= ub[3:] + r)


def test_fillet_of_several_parts_blends_them_and_apart_parts_are_a_plain_union():
    table = Asset("table")
    table.attach_part("top", Cube((0.4, 0.4, 0.03), center=(0, 0, 0.3)))
    table.attach_part("leg", Cylinder(0.02, height=0.3, center=(0, 0, 0.15)))
    filled = fillet(table, 0.02)
    assert volume(filled) > volume(boolean_union(table))
    apart = blend(Sphere(0.05), Sphere(0.05, center=(1, 0, 0)), radius=0.01)
    assert volume(apart) == pytest.approx(volume(boolean_union(Sphere(0.05), Sphere(0.05, center=(1, 0, 0)))))


def test_operators_do_not_follow_later_edits_of_their_input():
    a = Asset("a")
    a.attach_part("box", Cube(0.1))
    filled = fillet(a, 0.01)
    before = volume(filled)
    a.attach_part("far", Cube(0.1, center=(1, 0, 0)))
    assert volume(filled) == before


# -- smooth ---------------------------------------------------------------------------------------
def test_smooth_makes_a_cushion_within_a_small_bulge():
    slab = Cube((0.4, 0.4, 0.1))
    cushion = smooth(slab)
    lo, hi = shape_aabb(cushion)
    assert np.all(hi - lo >= [0.4, 0.4, 0.1])
    assert np.all(hi - lo <= [0.4 * 1.15, 0.4 * 1.15, 0.1 * 1.15])
    d = np.ones(3) / math.sqrt(3)
    assert shape_bounds_along(cushion, d)[1] < hi @ d - 0.2 * 0.25 * 0.1  # the corners are round
    assert shape_bounds_along(cushion, "+z")[1] == pytest.approx(hi[2])  # the top stays a face
    with pytest.raises(DslArgumentError, match="rounding must be in"):
        smooth(slab, rounding=2)


# -- deformers --------------------------------------------------------------------------------------
@SETTINGS
@given(angle=st.floats(-720, 720))
def test_twist_keeps_volume_and_height(angle):
    bar = Cube((0.1, 0.06, 0.5))
    out = twist(bar, angle)
    # the mesh is within tolerance * reach of the true surface, so the volume within that times the area
    reach, area = math.hypot(0.05, 0.03), 2 * (0.1 + 0.06) * 0.5 + 2 * 0.1 * 0.06
    assert abs(volume(out, 0.001) - 0.1 * 0.06 * 0.5) <= area * 0.001 * reach
    lo, hi = shape_aabb(out)
    assert hi[2] - lo[2] == pytest.approx(0.5, abs=1e-12)
    assert np.allclose(np.stack(shape_aabb(out)), mesh_box(out), atol=1e-12)


@SETTINGS
@given(s=st.floats(0.0, 3.0))
def test_taper_volume_is_the_closed_form(s):
    out = taper(Cube((0.2, 0.1, 0.4)), s)
    assert volume(out) == pytest.approx(0.2 * 0.1 * 0.4 * (1 + s + s * s) / 3, rel=1e-6)


@SETTINGS
@given(angle=st.floats(5, 180))
def test_bend_keeps_the_length_and_volume_of_a_symmetric_bar(angle):
    bar = Cube((0.04, 0.04, 0.6))
    out = bend(bar, angle, toward="+x")
    assert volume(out, 0.001) == pytest.approx(0.04 * 0.04 * 0.6, rel=2e-3)
    radius = 0.6 / math.radians(angle)
    hi = shape_max(out)
    if angle <= 90:  # the far end's centre sits on the arc
        assert hi[2] == pytest.approx(-0.3 + (radius + 0.02) * math.sin(math.radians(angle)), rel=1e-3)
    assert shape_min(out)[2] == pytest.approx(-0.3, abs=1e-9)


def test_bend_that_would_fold_is_refused_with_the_angle_that_works():
    with pytest.raises(DslArgumentError, match=r"use \|angle\| <"):
        bend(Cube((0.2, 0.02, 0.3)), 300, toward="+x")
    with pytest.raises(DslArgumentError, match="parallel"):
        bend(Cube(0.1), 30, axis="z", toward="-z")


# -- text_profile --------------------------------------------------------------------------------------
def test_text_profile_letters_have_their_holes_and_cap_height():
    assert len(text_profile("l", 1).contours()) == 1
    assert len(text_profile("o", 1).contours()) == 2
    assert len(text_profile("B", 1).contours()) == 3
    assert len(text_profile("8", 1).contours()) == 3
    lo, hi = text_profile("H", 0.02).bounds
    assert lo[1] == pytest.approx(0.0, abs=1e-12) and hi[1] == pytest.approx(0.02, rel=1e-9)


@SETTINGS
@given(size=st.floats(0.001, 1.0), word=st.sampled_from(["Moby Dick", "WAR AND PEACE", "Ulysses 1922"]))
def test_text_profile_area_is_plausible_and_scales_with_size_squared(size, word):
    p = text_profile(word, size)
    lo, hi = p.bounds
    box = float(np.prod(hi - lo))
    assert 0.1 * box < p.area < 0.7 * box  # ink covers a fraction of the line's box
    # curves are flattened for their own size (a 1 m word gets more points per curve than a 1 cm one)
    assert p.area == pytest.approx(text_profile(word, 1.0).area * size * size, rel=5e-3)
    assert hi[0] - lo[0] > len(word) * 0.4 * size


def test_text_profile_lines_alignment_and_errors():
    two = text_profile("AB\nC", 0.01, align="right")
    lo, hi = two.bounds
    assert hi[0] <= 1e-9 and lo[1] < -0.01  # right-aligned, second line below the first
    with pytest.raises(DslArgumentError, match="no glyph for"):
        text_profile("snow \u2603", 0.01)
    with pytest.raises(DslArgumentError, match="align must be one of"):
        text_profile("x", 0.01, align="justify")
    raised = extrude(text_profile("Moby Dick", 0.01), 0.001)
    _, man = solid(raised)
    assert man.volume() == pytest.approx(text_profile("Moby Dick", 0.01).area * 0.001, rel=1e-6)


def test_operator_results_export_and_render_like_any_solid(tmp_path):
    asset = Asset("demo")
    asset.attach_part("seat", round_edges(Cube((0.4, 0.4, 0.05)), 0.01))
    asset.attach_part("title", extrude(text_profile("Hi", 0.02), 0.002, center=(0, 0, 0.03)))
    path = export_glb(asset, tmp_path / "demo.glb")
    import trimesh

    loaded = trimesh.load(path)
    assert len(loaded.geometry) == 2


@pytest.mark.slow
def test_the_sandbox_runs_every_operator(app):
    """The zygote preloads what the operators import lazily (scipy.spatial, fontTools, the font):
    a child may not load modules or read package files."""
    source = """
from adsl import *
pot = blend(Sphere(0.1), Cylinder(0.015, (0.07, 0, 0), (0.17, 0, 0.06)), radius=0.015)
gem = round_edges(hull(Sphere(0.02), Cube(0.05, center=(0.04, 0, 0))), 0.005)
label = extrude(text_profile("Caf\\u00e9 8", 0.01), 0.001)
scene = Asset("all")
scene.attach_part("pot", pot)
scene.attach_part("gem", place_on_axis(translate_shape(gem, (0.4, 0, 0)), 0.0, axis="+z"))
scene.attach_part("label", place_on_axis(translate_shape(label, (0, 0.3, 0)), 0.0, axis="+z"))
scene.attach_part("cushion", place_on_axis(translate_shape(smooth(Cube((0.2, 0.2, 0.05))), (0.5, 0.5, 0)), 0.0, axis="+z"))
scene.attach_part("horn", place_on_axis(translate_shape(bend(taper(Cube((0.02, 0.02, 0.3)), 0.3), 60), (-0.5, 0, 0)), 0.0, axis="+z"))
"""
    ex = app.run(source, name="operators")
    assert ex.ok, ex.error


def test_smooth_with_creases_gives_a_closed_part_mesh():
    # the kernel's normals split each crease vertex in two; the part mesh must join them again
    import trimesh

    part = evaluate(smooth(Cube((0.3, 0.2, 0.1)), sharp_angle=60)).parts[0]
    mesh = trimesh.Trimesh(part.vertices, part.faces, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert len(np.unique(part.vertices.round(12), axis=0)) == len(part.vertices)
