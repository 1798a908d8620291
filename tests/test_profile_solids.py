"""Solids from profiles (adsl/profile_solids.py, adsl/lofts.py): volumes, watertightness,
exact bounds, integration with the rest of the language, and every error case."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adsl import *
from adsl.errors import DslArgumentError, DslTypeError
from adsl.evaluate import evaluate
from adsl.meshes import manifold_from_mesh

FINE = 1e-4


def volume(shape, tolerance=0.005) -> float:
    return sum(manifold_from_mesh(p.vertices, p.faces).volume() for p in evaluate(shape, tolerance).parts)


def closed_edges(vertices, faces) -> bool:
    """Every directed edge is matched by its opposite exactly once (closed, consistently oriented)."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    fwd = {tuple(x) for x in e.tolist()}
    return len(fwd) == len(e) and all((b, a) in fwd for a, b in fwd)


def vase_curve():
    return spline_points([(0, 0), (0.05, 0), (0.08, 0.05), (0.06, 0.16), (0.035, 0.22), (0.045, 0.26)])


def every_kind():
    th = np.linspace(0, np.pi, 24)
    return {
        "extrude": extrude(Rectangle((0.2, 0.1), radius=0.02), 0.3),
        "extrude_twist": extrude(Polygon([(0, 0), (0.2, 0), (0.1, 0.15)]), 0.2, twist=60, scale_top=0.5, axis="x"),
        "extrude_wall": extrude([(-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1), (0.1, 0.1)], 0.2, wall=0.01),
        "revolve": revolve(Rectangle((0.05, 0.1), center=(0.1, 0.05))),
        "revolve_partial": revolve(Circle(0.03, center=(0.2, 0)), angle=90),
        "vase": revolve(vase_curve(), wall=0.004),
        "loft": loft([Rectangle(0.2), Circle(0.08), Rectangle(0.1, radius=0.02)], [0, 0.2, 0.4]),
        "loft_wall": loft([Circle(0.15), Circle(0.08)], [0, 0.2], wall=0.005),
        "sweep": sweep(Circle(0.02), np.column_stack([0.2 * np.cos(th), 0.2 * np.sin(th), 0.1 * th])),
        "pipe": sweep(Circle(0.02) - Circle(0.015), [(0, 0, 0), (0, 0, 0.3), (0.2, 0, 0.3)]),
        "hull": hull(Sphere(0.05), Sphere(0.03, center=(0.3, 0, 0)), Cube(0.02, center=(0, 0.2, 0))),
    }


# -- volumes against closed forms ----------------------------------------------------------
def test_revolved_rectangle_is_a_ring():
    R, r, h = 0.5, 0.3, 0.2
    ring = revolve(Rectangle((R - r, h), center=((R + r) / 2, 0)))
    exact = math.pi * (R * R - r * r) * h
    assert volume(ring) == pytest.approx(exact, rel=2 * 0.005)
    assert volume(ring, FINE) == pytest.approx(exact, rel=2 * FINE)


def test_revolved_disk_is_a_torus_by_pappus():
    R, r = 0.5, 0.1
    torus = revolve(Circle(r, center=(R, 0)))
    exact = 2 * math.pi**2 * R * r * r
    assert volume(torus) == pytest.approx(exact, rel=4 * 0.005)  # both circles are inscribed polygons
    assert volume(torus, FINE) == pytest.approx(exact, rel=4 * FINE)


def test_extrusion_is_area_times_height_and_frustum_with_scale_top():
    tri = Polygon([(0, 0), (0.3, 0), (0.1, 0.2)])
    h = 0.7
    assert volume(extrude(tri, h)) == pytest.approx(tri.area * h, rel=1e-12)
    for s in (0.0, 0.5, 2.0):
        assert volume(extrude(tri, h, scale_top=s)) == pytest.approx(h * tri.area * (1 + s + s * s) / 3, rel=1e-9)
    # a twist keeps every section's area, so the volume
    assert volume(extrude(Rectangle(1), 2, twist=90)) == pytest.approx(2.0, rel=1e-3)


def test_hull_of_a_cubes_corners_is_the_cube():
    e = 1e-3
    corners = [Cube(e, center=(x, y, z)) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    box = hull(*corners)
    assert volume(box) == pytest.approx((1 + e) ** 3, rel=1e-12)
    lo, hi = shape_aabb(box)
    assert lo == pytest.approx([-e / 2] * 3) and hi == pytest.approx([1 + e / 2] * 3)
    assert list(box.parts) == [f"op_{i}" for i in range(8)]


def test_loft_of_equal_squares_is_a_prism():
    for smooth in (True, False):
        prism = loft([Rectangle(0.4)] * 4, [0, 0.1, 0.5, 0.6], smooth=smooth)
        assert volume(prism) == pytest.approx(0.16 * 0.6, rel=1e-12)
        lo, hi = shape_aabb(prism)
        assert lo == pytest.approx([-0.2, -0.2, 0]) and hi == pytest.approx([0.2, 0.2, 0.6])


def test_ruled_loft_between_squares_is_a_frustum():
    a, b, h = 0.4, 0.2, 0.3
    frustum = loft([Rectangle(a), Rectangle(b)], [0, h], smooth=False)
    assert volume(frustum) == pytest.approx(h * (a * a + a * b + b * b) / 3, rel=1e-9)


def test_sweep_volumes_follow_pappus():
    r, R = 0.05, 1.0
    th = np.linspace(0, np.pi, 200)
    half = sweep(Circle(r), np.column_stack([R * np.cos(th), R * np.sin(th), 0 * th]))
    assert volume(half, FINE) == pytest.approx(math.pi**2 * R * r * r, rel=3e-3)
    ring = np.linspace(0, 2 * np.pi, 129)
    loop = sweep(Rectangle(0.1), np.column_stack([np.cos(ring), np.sin(ring), 0 * ring]))
    assert volume(loop) == pytest.approx(2 * math.pi * 0.01, rel=1e-3)
    bent = sweep(Circle(0.05) - Circle(0.04), [(0, 0, 0), (1, 0, 0), (1, 1, 0)])  # mitred elbow
    assert volume(bent, FINE) == pytest.approx(math.pi * (0.05**2 - 0.04**2) * 2, rel=1e-3)


@pytest.mark.slow
def test_walls_are_uniform_shells():
    t = 0.01
    channel = extrude([(-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1), (0.1, 0.1)], 1.0, wall=t)  # a U, open at the top
    assert volume(channel) == pytest.approx((0.2 * t + 2 * (0.2 - t) * t) * 1.0, rel=1e-9)
    R, H = 0.1, 0.3
    cup = revolve([(0, 0), (R, 0), (R, H)], wall=t)  # floor on the axis, open rim
    exact = math.pi * R * R * t + math.pi * (R * R - (R - t) ** 2) * (H - t)
    assert volume(cup, FINE) == pytest.approx(exact, rel=1e-3)
    assert shape_size(cup) == pytest.approx([2 * R, 2 * R, H])
    sleeve = loft([Circle(0.1), Circle(0.1)], [0, 0.5], wall=t)  # open at both ends
    assert volume(sleeve, FINE) == pytest.approx(math.pi * (0.01 - 0.09**2) * 0.5, rel=1e-3)
    hollow_ring = revolve(Circle(0.05, center=(0.2, 0)), wall=t)  # a closed profile: hollow all round
    assert volume(hollow_ring, FINE) == pytest.approx(2 * math.pi**2 * 0.2 * (0.05**2 - 0.04**2), rel=2e-3)


# -- every result is a closed solid, and behaves as a leaf ------------------------------------
@pytest.mark.parametrize("name", list(every_kind()))
def test_every_solid_is_watertight_with_its_kind(name):
    shape = every_kind()[name]
    part = evaluate(shape).parts[0]
    assert closed_edges(part.vertices, part.faces), name
    assert manifold_from_mesh(part.vertices, part.faces).volume() > 0
    assert part.kind == name.split("_")[0].replace("vase", "revolve").replace("pipe", "sweep").replace(
        "hull", "boolean"
    )


def test_profile_solids_work_with_layouts_booleans_and_transforms():
    base = Cube((0.4, 0.4, 0.02), center=(0, 0, 0.01))
    vase = place_on_axis(revolve(vase_curve(), wall=0.004), base, "+z")
    assert shape_min(vase)[2] == pytest.approx(0.02, abs=1e-12)
    handle = align_anchors(sweep(Circle(0.005), [(0, 0, 0), (0.05, 0, 0), (0.05, 0, 0.1)]), vase, "left", "right")
    assert shape_min(handle)[0] == pytest.approx(shape_max(vase)[0], abs=1e-12)
    cut = boolean_difference(extrude(Rectangle(0.2), 0.1), Cylinder(0.05, height=0.2))
    assert volume(cut) == pytest.approx(0.2 * 0.2 * 0.1 - volume(Cylinder(0.05, height=0.1)), rel=1e-9)
    big = scale_shape(extrude(Rectangle(1), 1), 2, center=(0, 0, 0))
    assert shape_size(big) == pytest.approx([2, 2, 2])
    row = stack_shapes([loft([Circle(0.1), Rectangle(0.1)], [0, 0.1]) for _ in range(3)], "+x", gap=0.01)
    assert len(evaluate(row).parts) == 3
    copy = vase.copy()
    assert shape_aabb(copy)[1] == pytest.approx(shape_aabb(vase)[1])
    assert vase.kind == "revolve" and vase.is_solid and "angle=360" in repr(vase)


def test_profile_solids_take_colour_alpha_and_material():
    from adsl.errors import AdslError

    for make in (
        lambda **kw: extrude(Rectangle(0.1), 0.1, **kw),
        lambda **kw: revolve(vase_curve(), wall=0.004, **kw),
        lambda **kw: loft([Circle(0.05), Circle(0.03)], [0, 0.1], **kw),
        lambda **kw: sweep(Circle(0.01), [(0, 0, 0), (0, 0, 0.1)], **kw),
    ):
        part = evaluate(make(color=(0.5, 0.25, 0), alpha=0.5, material="ceramic")).parts[0]
        assert part.color == (0.5, 0.25, 0.0) and part.alpha == 0.5 and part.material == "ceramic"
        assert part.density == 2400.0
        with pytest.raises(AdslError, match="unknown material 'marble'"):
            make(material="marble")
        with pytest.raises(AdslError, match="color"):
            make(color=(2, 0, 0))


def test_extrude_and_revolve_axis_and_center():
    up = extrude(Rectangle((0.2, 0.1)), 1.0, center=(1, 2, 3))
    assert shape_aabb(up)[0] == pytest.approx([0.9, 1.95, 2.5]) and shape_aabb(up)[1] == pytest.approx([1.1, 2.05, 3.5])
    along_x = extrude(Rectangle((0.2, 0.1)), 1.0, axis="x")
    assert shape_size(along_x) == pytest.approx([1.0, 0.1, 0.2])
    down = revolve([(0, 0), (0.1, 0), (0.1, 0.3), (0, 0.3)], axis="-z", center=(0, 0, 1))
    assert shape_aabb(down)[0] == pytest.approx([-0.1, -0.1, 0.7]) and shape_max(down)[2] == pytest.approx(1.0)
    quarter = revolve(Rectangle((0.1, 0.1), center=(0.15, 0.05)), angle=90)
    lo, hi = shape_aabb(quarter)
    assert lo == pytest.approx([0, 0, 0], abs=1e-12) and hi == pytest.approx([0.2, 0.2, 0.1])


def test_exports_and_manifest_take_profile_solids(tmp_path):
    scene = Asset("Kinds")
    for name, shape in every_kind().items():
        scene.attach_part(name, translate_shape(shape, (len(scene.parts), 0, 0)))
    for suffix in ("glb", "obj", "stl", "ply"):
        export_mesh(scene, str(tmp_path / f"s.{suffix}"))
        assert (tmp_path / f"s.{suffix}").stat().st_size > 1000
    export_urdf(scene, str(tmp_path / "u" / "robot.urdf"), collision="mesh")  # (convex pieces: CoACD, slow)
    assert (tmp_path / "u" / "robot.urdf").read_text().count("<mesh") >= 1
    manifest = export_manifest(scene)
    types = [c["primitives"][0]["type"] for c in manifest["children"].values()]
    assert types == [
        "extrude",
        "extrude",
        "extrude",
        "revolve",
        "revolve",
        "revolve",
        "loft",
        "loft",
        "sweep",
        "sweep",
        "boolean",
    ]
    import json

    json.dumps(manifest)  # plain data all through


# -- exact bounds under random rotations ------------------------------------------------------
_SHAPES = every_kind()


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(sorted(_SHAPES)),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(lambda v: math.hypot(*v) > 0.1),
    st.floats(-180, 180),
    st.floats(0.5, 2.0),
)
def test_bounds_stay_exact_under_rotation(name, axis, angle, stretch):
    shape = rotate_shape(scale_shape(_SHAPES[name], (1, stretch, 1)), axis=axis, angle=angle)
    lo, hi = shape_aabb(shape)
    part = evaluate(shape).parts[0]
    mlo, mhi = part.vertices.min(axis=0), part.vertices.max(axis=0)
    slack = 1e-9 * max(1.0, float(np.abs(hi).max()))
    assert np.all(mlo >= lo - slack) and np.all(mhi <= hi + slack)  # the mesh lies inside the box
    assert np.all(mlo - lo <= part.deviation + slack) and np.all(hi - mhi <= part.deviation + slack)  # tightly


# -- errors ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: revolve([(0, 0), (0.1, 0), (-0.05, 0.2)]), r"profile\[2\] = \(-0.05, 0.2\) has r < 0"),
        (lambda: revolve(Circle(0.1, center=(0.05, 0))), r"the profile crosses the axis \(it reaches r = -0.05"),
        (lambda: revolve(Rectangle(0.1), angle=0), r"angle must be in \(0, 360\] degrees, got 0"),
        (lambda: revolve(Rectangle(0.1, center=(0.1, 0)), angle=400), "angle must be in"),
        (lambda: extrude(Rectangle(1), math.nan), "height must be"),
        (lambda: extrude(Rectangle(1), 1, twist=math.inf), "twist must be"),
        (lambda: extrude(Rectangle(1), 1, scale_top=-1), "scale_top must be >= 0"),
        (lambda: extrude(Rectangle(1), 0), "height must be"),
        (lambda: extrude([(0, 0), (1, 1), (1, 0), (0, 1)], 1), "self-intersecting"),
        (lambda: extrude([(0, 0), (1, 0)], 1), "at least 3 points"),
        (lambda: extrude([(0, 0), (1, 0), (2, 0)], 1), "zero area"),
        (lambda: extrude([(-0.1, 0), (0, -0.1), (0.1, 0)], 1, wall=0.2), "wall=0.2 fills the whole profile"),
        (lambda: revolve([(0, 0), (0.1, 0), (0.1, 0.2)], wall=-1), "wall must be > 0"),
        # a bottle whose 17 mm neck a 50 mm wall would fill solid, sealing the belly's cavity
        (
            lambda: revolve([(0, 0), (0.08, 0), (0.09, 0.1), (0.06, 0.2), (0.017, 0.25), (0.017, 0.32)], wall=0.05),
            "wall=0.05 closes the inside off from the open end",
        ),
        (lambda: loft([Rectangle(1)], [0]), "needs at least 2 sections, got 1"),
        (lambda: loft([Rectangle(1), Rectangle(1)], [0, 1, 2]), "one height per profile: 2 profiles but 3 heights"),
        (lambda: loft([Rectangle(1), Rectangle(1)], [1, 1]), r"heights must increase strictly, but heights\[0\] = 1"),
        (lambda: loft([Rectangle(1), Rectangle(1) - Rectangle(0.5)], [0, 1]), r"profiles\[1\] has a hole"),
        (lambda: loft([Rectangle(1), Circle(0.1) | Circle(0.1, center=(1, 0))], [0, 1]), "2 separate pieces"),
        (lambda: loft([Rectangle(1), Rectangle(1)], [0, math.nan]), "heights must be finite"),
        (lambda: loft(Rectangle(1), [0, 1]), "profiles must be a list"),
        (lambda: loft([Circle(0.1), Circle(0.1)], [0, 1], wall=0.2), r"wall=0.2 fills the whole of profiles\[0\]"),
        (lambda: sweep(Circle(0.1), [(0, 0, 0)]), "path needs at least 2 points, got 1"),
        (lambda: sweep(Circle(0.1), [(0, 0, 0), (0, 0, 0)]), "at least 2 distinct points"),
        (lambda: sweep(Circle(0.1), [(0, 0), (1, 1)]), "3D points"),
        (lambda: sweep(Circle(0.1), [(0, 0, 0), (1, 0, math.nan)]), r"path\[1\] .* is not finite"),
        (
            lambda: sweep(Circle(0.5), [(0, 0, 0), (1, 0, 0), (1, 0.1, 0), (0, 0.2, 0)]),
            r"the path bends tighter than the profile near path\[\d\].*bend radius there is about",
        ),
        (lambda: sweep(Circle(0.1), [(0, 0, 0), (1, 0, 0), (0, 0, 0)]), "turns straight back on itself"),
        (lambda: hull(), "needs at least 1 shape"),
        (lambda: hull(Rectangle(1)), "must be an Asset"),
    ],
)
def test_errors_name_argument_value_and_fix(call, match):
    with pytest.raises((DslArgumentError, DslTypeError), match=match):
        call()


def test_checks_see_the_real_surfaces():
    from adsl.checks import check_constraints

    table = Cube((0.4, 0.4, 0.02), center=(0, 0, 0.01))
    vase = place_on_axis(revolve(vase_curve(), wall=0.004, color=(0.2, 0.4, 0.8)), table, "+z")
    lifted = translate_shape(vase, (0.12, 0, 0.01))  # floats 1 cm above the table
    scene = Asset("Still")
    scene.attach_part("table", table)
    scene.attach_part("vase", vase)
    scene.attach_part("lifted", lifted)
    report = check_constraints(
        scene,
        [
            {"id": "rests", "kind": "supported_by", "a": "vase", "b": "table"},
            {"id": "floats", "kind": "supported_by", "a": "lifted", "b": "table"},
        ],
        defaults=False,
    )
    verdicts = {v.id: v.passed for v in report.verdicts}
    assert verdicts == {"rests": True, "floats": False}


def test_loft_between_a_disk_and_a_concave_star_is_a_closed_solid():
    angles = np.arange(10) * np.pi / 5
    radii = np.where(np.arange(10) % 2, 0.1, 0.04)
    star = Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    for smooth in (True, False):
        shape = loft([Circle(0.1), star, Circle(0.05)], [0, 0.2, 0.3], smooth=smooth)
        part = evaluate(shape).parts[0]
        assert closed_edges(part.vertices, part.faces)
        assert 0 < manifold_from_mesh(part.vertices, part.faces).volume() < math.pi * 0.01 * 0.3


def test_an_absurd_twist_is_a_dsl_error_naming_it():
    """twist=1e308 asked the kernel for more divisions than an int holds: a bare TypeError."""
    from adsl.errors import DslArgumentError

    with pytest.raises(DslArgumentError, match=r"extrude: twist must be within \+-36000 degrees"):
        extrude(Rectangle(1), 2, twist=1e308)
    assert volume(extrude(Rectangle(1), 2, twist=-3600)) == pytest.approx(2.0, rel=0.05)  # ten turns still build


# -- loft correspondence ------------------------------------------------------------------------------
def _star_outline(amps, phases, n, start, skew, scale, reverse):
    """A smooth star-shaped outline sampled by n points, unevenly (skew), from angle ``start``."""
    t = 2 * np.pi * np.arange(n) / n
    t = t + skew * np.sin(t) + start
    r = 1 + sum(a * np.cos((j + 2) * t + p) for j, (a, p) in enumerate(zip(amps, phases, strict=True)))
    c = 0.05 * np.column_stack([r * np.cos(t) * scale[0], r * np.sin(t) * scale[1]])
    return c[::-1] if reverse else c


def _polygon_area(c):
    x, y = c[:, 0], c[:, 1]
    return 0.5 * abs(x @ np.roll(y, -1) - y @ np.roll(x, -1))


sampling = st.tuples(st.integers(40, 160), st.floats(0, 2 * np.pi), st.floats(0, 0.9), st.booleans())


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    amps=st.lists(st.floats(0, 0.35), min_size=1, max_size=3),
    phase=st.floats(0, 2 * np.pi),
    low=sampling,
    high=sampling,
    sx=st.floats(0.5, 2),
    sy=st.floats(0.5, 2),
)
def test_a_loft_between_sections_that_differ_only_in_size_does_not_twist(amps, phase, low, high, sx, sy):
    # the guitar neck: two sections of one shape (the heel wider and deeper than the nut), each drawn
    # with its own point count, start, orientation and uneven spacing; the straight loft's middle must
    # be the same shape at the mean size. A twisted or pinched middle loses area (up to 11 % before).
    phases = [phase * (j + 1) for j in range(len(amps))]
    a = _star_outline(amps, phases, low[0], low[1], low[2], (1, 1), low[3])
    b = _star_outline(amps, phases, high[0], high[1], high[2], (sx, sy), high[3])
    part = evaluate(loft([Polygon(a), Polygon(b)], [0, 1], smooth=False)).parts[0]
    middle = manifold_from_mesh(part.vertices, part.faces).slice(0.5).area()
    shape = (_polygon_area(a) + _polygon_area(b) / (sx * sy)) / 2  # the shape's area at scale 1
    assert middle == pytest.approx(shape * (1 + sx) / 2 * (1 + sy) / 2, rel=0.015)


def test_loft_pinch_check_refuses_collapsing_rings():
    from adsl.lofts import _check_pinch

    square = np.array([(1, 0), (0, 1), (-1, 0), (0, -1)], dtype=float)
    rings = np.stack([np.column_stack([square, np.zeros(4)]), np.column_stack([-square, np.ones(4)])])
    with pytest.raises(DslArgumentError, match=r"the surface pinches between profiles\[0\] and profiles\[1\]"):
        _check_pinch(rings, np.stack([square, -square]), np.array([0.0, 1.0]), "loft")
