"""2D profiles (adsl/profiles.py) and spline curves (adsl/curves.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adsl import *
from adsl.errors import DslArgumentError, DslTypeError
from adsl.profiles import Profile


def test_profile_areas_match_closed_forms():
    assert Rectangle((2, 1)).area == pytest.approx(2.0)
    r = 0.2
    assert Rectangle((2, 1), radius=r).area == pytest.approx(2 - (4 - math.pi) * r * r, rel=2e-3)
    assert Circle(1).area == pytest.approx(math.pi, rel=2e-2)  # inscribed 32-gon at the default tolerance
    ring = Circle(1, center=(3, 0)) - Circle(0.5, center=(3, 0))
    assert ring.has_holes and ring.pieces == 1
    assert ring.area == pytest.approx(Circle(1).area - Circle(0.5).area)
    tri = Polygon([(0, 0), (1, 0), (0, 1)])
    assert tri.area == pytest.approx(0.5) and isinstance(tri, Profile)
    framed = Polygon([(0, 0), (2, 0), (2, 2), (0, 2)], holes=[[(0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (0.5, 1.5)]])
    assert framed.area == pytest.approx(3.0) and framed.has_holes


def test_profile_winding_and_closing_point_do_not_matter():
    ccw = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    cw = Polygon([(0, 1), (1, 1), (1, 0), (0, 0), (0, 1)])  # clockwise, first point repeated
    assert ccw.area == pytest.approx(cw.area) == pytest.approx(1.0)


def test_profile_combinations_and_offsets():
    a, b = Rectangle(1), Rectangle(1, center=(0.5, 0))
    assert (a | b).area == pytest.approx(1.5)
    assert profile_union(a, b).area == pytest.approx(1.5)
    assert (a - b).area == pytest.approx(0.5)
    assert (a & b).area == pytest.approx(0.5) == profile_intersection(a, b).area
    assert profile_difference(a, b).area == pytest.approx(0.5)
    grown = offset_profile(a, 0.1)  # a rounded square: 1 + 4 * 0.1 + pi * 0.01
    assert grown.area == pytest.approx(1.4 + math.pi * 0.01, rel=1e-3)
    assert offset_profile(a, -0.1).area == pytest.approx(0.64)
    lo, hi = grown.bounds
    assert lo == pytest.approx([-0.6, -0.6]) and hi == pytest.approx([0.6, 0.6])
    assert offset_profile([(0, 0), (1, 0), (0, 1)], 0.01).area > 0.5  # a point list is a Polygon


def test_circles_follow_the_tolerance():
    coarse, fine = Circle(1).contours(0.01)[0], Circle(1).contours(1e-4)[0]
    assert len(fine) > len(coarse)
    assert np.allclose(np.linalg.norm(fine, axis=1), 1.0)
    assert Circle(1).deviation(1e-4) < Circle(1).deviation(0.01) <= 0.01


@pytest.mark.parametrize(
    "make, match",
    [
        (
            lambda: Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]),
            r"points is self-intersecting: edge points\[0\]->points\[1\] meets",
        ),
        (lambda: Polygon([(0, 0), (1, 0)]), r"points needs at least 3 points, got 2"),
        (lambda: Polygon([(0, 0), (1, 0), (2, 0)]), "enclose zero area"),
        (lambda: Polygon([(0, 0), (1, 0), (math.nan, 1)]), r"points\[2\] = \(0?nan, 1.0\) is not finite"),
        (lambda: Polygon([(0, 0), (1, 0), (1, 0), (0, 1)]), r"points\[1\] and points\[2\] are the same point"),
        (
            lambda: Polygon([(0, 0), (1, 0), (1, 1)], holes=[[(0.5, 0.2), (2, 0.2), (2, 0.5)]]),
            r"holes\[0\] is not inside the outline",
        ),
        (lambda: Circle(-1), "radius must be > 0"),
        (lambda: Circle(1, center=(0, 0, 0)), "center must be 2 numbers"),
        (lambda: Rectangle((1, 0)), "size entries must be > 0"),
        (lambda: Rectangle(1, radius=0.6), r"radius must be <= min\(size\)/2 = 0.5, got 0.6"),
        (lambda: offset_profile(Rectangle(1), -0.6), "delta=-0.6 removes the whole profile"),
        (lambda: offset_profile(Rectangle(1), 0), "delta must be non-zero"),
        (lambda: Rectangle(1) - Rectangle(2), "the cutters remove the whole base profile"),
        (lambda: Rectangle(1) & Rectangle(1, center=(5, 0)), "do not overlap"),
    ],
)
def test_profile_errors_name_argument_value_and_fix(make, match):
    with pytest.raises((DslArgumentError, DslTypeError), match=match):
        make()


def test_a_non_profile_is_a_type_error():
    with pytest.raises(DslTypeError, match="profile must be a Profile .* or a list of 2D points, got 3"):
        offset_profile(3, 0.1)
    with pytest.raises(DslTypeError, match="must be a list of 2D points"):
        Polygon("square")


def test_spline_points_pass_through_every_control_point():
    ctrl = np.array([(0.0, 0.0), (0.1, 0.05), (0.12, 0.2), (0.05, 0.3)])
    pts = spline_points(ctrl)
    for c in ctrl:
        assert np.min(np.linalg.norm(pts - c, axis=1)) < 1e-12
    assert np.allclose(pts[0], ctrl[0]) and np.allclose(pts[-1], ctrl[-1])
    assert len(spline_points(ctrl, samples=40)) == 40
    closed = spline_points([(1, 0, 0), (0, 1, 0), (-1, 0, 0), (0, -1, 0)], closed=True)
    assert closed.shape[1] == 3 and not np.allclose(closed[0], closed[-1])
    # smooth enough: neighbouring segments turn by at most one circle segment's angle (32 at 0.5 %)
    d = np.diff(pts, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    turn = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", d[1:], d[:-1]), -1, 1)))
    assert turn.max() < 360 / 32 * 1.5


def test_spline_of_points_on_a_circle_stays_near_it():
    th = np.linspace(0, 2 * np.pi, 9)[:-1]
    pts = spline_points(np.column_stack([np.cos(th), np.sin(th)]), closed=True)
    assert np.abs(np.linalg.norm(pts, axis=1) - 1).max() < 0.01


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: spline_points([(0, 0)]), "needs at least 2 points, got 1"),
        (lambda: spline_points([(0, 0), (1, math.inf)]), r"points\[1\] .* is not finite"),
        (lambda: spline_points([(0, 0), (1, 1), (2, 0)], samples=2), "samples=2 is fewer than the 3 control points"),
        (lambda: spline_points([(0, 0), (1, 1)], samples=2.5), "samples must be a whole number"),
        (lambda: spline_points([(0, 0, 0, 0), (1, 1, 1, 1)]), "2D or 3D points"),
    ],
)
def test_spline_errors(call, match):
    with pytest.raises((DslArgumentError, DslTypeError), match=match):
        call()
