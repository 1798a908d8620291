"""The default checks' budget: pruning loses no verdict, and a pile of parts
that all overlap stops at the deadline with a warning instead of hanging."""

from __future__ import annotations

import itertools
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from adsl import Asset, Cube, Sphere
from adsl.checks import budget, default_checks
from adsl.checks.context import DEEP_OVERLAP
from adsl.checks.geometry import Geometry
from adsl.evaluate import evaluate

# slow: piles of up to 1000 overlapping parts checked to their deadline: 4-25 s a test
pytestmark = pytest.mark.slow


def pile(n: int, spread: float = 0.3, seed: int = 0):
    a = Asset("pile")
    rng = np.random.default_rng(seed)
    for i in range(n):
        a.attach_part(f"s{i}", Sphere(0.1, center=tuple(rng.uniform(0, spread, 3))))
    return evaluate(a)


def by_id(report) -> dict:
    return {v.id: v for v in report.verdicts}


def test_160_overlapping_spheres_stop_at_the_budget():
    scene = pile(160)
    started = time.perf_counter()
    with budget.limit(1.0):
        report = default_checks(scene)
    elapsed = time.perf_counter() - started
    verdicts = by_id(report)
    cut = verdicts["default:overlap:budget"]
    assert cut.severity == "warning" and not cut.passed
    assert cut.message.startswith("too many overlapping parts to check in 1 s:")
    assert "the worst untested" in cut.message and len(cut.parts) >= 2
    # What was tested is still reported, worst first; nothing claims the pile is clean.
    assert not report.passed, report.summary
    assert "default:overlap" not in verdicts  # no "no two parts interpenetrate" pass
    assert any(k.startswith("default:overlap:s") for k in verdicts)
    assert elapsed < 1.0 + 8.0, elapsed  # the deadline plus the fixed (linear) work; not a hang


def test_1000_overlapping_parts_stop_at_the_budget():
    scene = pile(1000)
    started = time.perf_counter()
    with budget.limit(1.0):
        report = default_checks(scene)
    assert time.perf_counter() - started < 1.0 + 15.0
    verdicts = by_id(report)
    assert not verdicts["default:overlap:budget"].passed
    connected = verdicts["default:connected"]
    # Contacts taken on trust once the time was spent: a warning, never a pass.
    assert not connected.passed and connected.severity == "warning"
    assert "taken as touching" in connected.message


def test_a_scene_within_the_budget_gets_no_budget_warning():
    report = default_checks(pile(6, spread=0.5))
    assert "default:overlap:budget" not in by_id(report)
    assert by_id(report)["default:connected"].severity == "error"


def test_the_budget_is_shared_by_nested_checks():
    with budget.limit(123.0) as outer:
        with budget.limit(1.0) as inner:
            assert inner is outer and budget.current().seconds == 123.0
    assert budget.current().seconds == float("inf")


def _deep_pairs_brute_force(scene) -> set[tuple[str, str]]:
    geo = Geometry(scene)
    out = set()
    for i, j in itertools.combinations(range(geo.n), 2):
        vol = geo.overlap_box(i, j)[0]
        smaller = min(abs(geo.volumes[i]), abs(geo.volumes[j]))
        if vol > 0 and (smaller <= 0 or vol / smaller > DEEP_OVERLAP):
            out.add(tuple(sorted((scene.parts[i].path, scene.parts[j].path))))
    return out


@settings(max_examples=15, deadline=None)
@given(
    st.lists(
        st.tuples(st.booleans(), st.floats(0.05, 0.3), st.tuples(*[st.floats(0, 0.6)] * 3)),
        min_size=2,
        max_size=7,
    )
)
def test_pruning_loses_no_deep_overlap(shapes):
    """Every pair the exact test would call deep is reported, whatever the box pruning dropped."""
    a = Asset("mix")
    for k, (is_cube, size, center) in enumerate(shapes):
        shape = Cube((size, size * 0.7, size * 1.3), center=center) if is_cube else Sphere(size / 2, center=center)
        a.attach_part(f"p{k}", shape)
    scene = evaluate(a)
    reported = {
        tuple(sorted(v.parts))
        for v in default_checks(scene).verdicts
        if v.id and v.id.startswith("default:overlap:p") and not v.passed
    }
    assert reported == _deep_pairs_brute_force(scene)
