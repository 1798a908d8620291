"""Segment counts from each curve's size against one chord error, and the resolution= override."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from adsl import *
from adsl.errors import DslArgumentError
from adsl.evaluate import evaluate
from adsl.tessellation import DEFAULT_TOLERANCE, MAX_SEGMENTS, MIN_SEGMENTS, chord_error, circle_segments

CHORD = chord_error(DEFAULT_TOLERANCE)


def _part(shape, tolerance=DEFAULT_TOLERANCE):
    return evaluate(shape, tolerance).parts[0]


def test_the_default_chord_error_is_a_fifth_of_a_millimetre():
    assert CHORD == pytest.approx(2e-4)
    assert circle_segments(0.04, DEFAULT_TOLERANCE) == 32  # a 4 cm radius keeps its old count


@settings(max_examples=60, deadline=None)
@given(kind=st.sampled_from(["sphere", "cylinder", "cone", "torus", "capsule", "tube"]), radius=st.floats(0.001, 1.0))
def test_every_curved_primitive_stays_within_the_chord_error_of_its_own_size(kind, radius):
    shape = {
        "sphere": lambda: Sphere(radius),
        "cylinder": lambda: Cylinder(radius, height=radius),
        "cone": lambda: Cone(radius, radius / 3, height=radius),
        "torus": lambda: Torus(radius, radius / 4),
        "capsule": lambda: Capsule(radius, height=4 * radius),
        "tube": lambda: Tube(radius, radius / 2, height=radius),
    }[kind]()
    part = _part(shape)
    # within the chord error unless the 12-segment floor already beats it (then well under it)
    floor = (1 + 1 / 4 if kind == "torus" else 1) * radius * (1 - math.cos(math.pi / MIN_SEGMENTS))
    assert part.deviation <= max(CHORD, floor) * (1 + 1e-9), (kind, radius)
    lo, hi = part.bounds  # bounds stay exact: the mesh never leaves them
    assert np.all(part.vertices >= lo - 1e-12) and np.all(part.vertices <= hi + 1e-12)


def test_a_thin_rim_is_cheap_and_a_big_shade_is_smooth():
    rim = _part(Torus(0.15, 0.0015))
    assert len(rim.faces) < 4000  # 29 184 when the count followed the wire's radius alone
    shade = _part(Cone(0.2, 0.1, height=0.3))
    around = len(np.unique(np.round(np.arctan2(shade.vertices[:, 1], shade.vertices[:, 0]), 9)))
    assert around >= 72  # 32 before: a 40 cm shade looked polygonal
    assert shade.deviation <= CHORD


def test_counts_are_clamped_and_follow_the_tolerance():
    assert circle_segments(1e-5, DEFAULT_TOLERANCE) == MIN_SEGMENTS
    assert circle_segments(100.0, DEFAULT_TOLERANCE) == MAX_SEGMENTS
    coarse, fine = (len(_part(Sphere(0.1), t).faces) for t in (0.02, 0.002))
    assert fine > coarse


def test_resolution_overrides_the_count_and_bad_values_are_named():
    assert len(_part(Cylinder(0.5, height=1, resolution=8)).faces) == 4 * 8 - 4
    exact = _part(Cylinder(0.5, height=1, resolution=8)).bounds
    assert np.allclose(exact, [[-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]])
    assert len(_part(revolve([(0, 0), (0.2, 0), (0.2, 0.1), (0, 0.1)], resolution=16)).faces) == 16 * 4
    for bad in (10, 2.5, True, 0, 2048, "64"):
        with pytest.raises(DslArgumentError, match=r"Sphere: resolution is the number of segments.*got"):
            Sphere(0.1, resolution=bad)
    with pytest.raises(DslArgumentError, match="revolve: resolution"):
        revolve([(0, 0), (0.2, 0), (0.2, 0.1)], resolution=6)


def test_profile_curves_each_get_their_own_count():
    big, small = Circle(0.3), Circle(0.003)
    assert len(big.contours()[0]) > 3 * len(small.contours()[0])
    assert (big | small).deviation() <= CHORD


def _gap_to_polyline(points: np.ndarray, line: np.ndarray) -> float:
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.clip(np.einsum("pij,ij->pi", points[:, None, :] - a[None], ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    near = a[None] + t[..., None] * ab[None]
    return float(np.linalg.norm(points[:, None, :] - near, axis=2).min(axis=1).max())


@pytest.mark.parametrize("scale", [0.01, 0.05, 0.25, 0.6, 2.0])
def test_spline_samples_follow_the_chord_error_at_any_size(scale):
    ctrl = np.array([(0, 0), (0.2, 0), (0.32, 0.24), (0.16, 0.8), (0.2, 1.0)]) * scale
    pts = spline_points(ctrl)
    true = spline_points(ctrl, samples=4000)
    # within the chord error at any size (the old 32-per-turn angle rule: 18 points always, 0.81 mm at
    # 0.25 m and 6.5 mm at 2 m; now 9 points at 1 cm, 33 at 0.25 m, 90 at 2 m)
    assert _gap_to_polyline(true, pts) <= 1.1 * CHORD
    assert len(pts) > len(spline_points(ctrl / 10)) or scale < 0.05  # a small curve needs fewer points
