"""Stored convex decompositions: reused across processes, never trusted blindly."""

from __future__ import annotations

import numpy as np
import pytest

from adsl import Cylinder, boolean_difference
from adsl.evaluate import evaluate
from adsl.export import collision, hull_store


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("ADSL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    return tmp_path / "hulls"


def _ring():
    ring = boolean_difference(Cylinder(0.1, height=0.05), Cylinder(0.07, height=0.2))
    part = evaluate(ring).parts[0]
    return part.vertices, part.faces


def _files(store):
    return sorted(store.rglob("*.npz")) if store.exists() else []


@pytest.mark.slow
def test_a_decomposition_is_stored_once_and_read_back_by_a_fresh_cache(store, monkeypatch):
    v, f = _ring()
    first = collision.convex_pieces(v, f)
    assert len(first) > 1 and len(_files(store)) == 1
    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())  # as a new process would start
    monkeypatch.setattr(collision, "_raw_pieces", lambda *a: pytest.fail("decomposed again"))
    again = collision.convex_pieces(v + 0.5, f)  # the key is translation-invariant
    assert len(again) == len(first)
    for (a, fa), (b, fb) in zip(first, again, strict=True):
        assert np.allclose(a + 0.5, b) and (fa == fb).all()


@pytest.mark.slow
def test_a_damaged_or_forged_file_is_ignored_and_rewritten(store, monkeypatch):
    v, f = _ring()
    expected = collision.convex_pieces(v, f)
    (path,) = _files(store)
    bad_faces = {"count": np.array(1), "v0": np.zeros((4, 3)), "f0": np.array([[0, 1, 99]])}
    for content in (b"not a zip", None):
        monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
        if content is None:
            np.savez(path, **bad_faces)  # a face pointing past the vertices
        else:
            path.write_bytes(content)
        assert hull_store.load(path.stem) is None
        assert len(collision.convex_pieces(v, f)) == len(expected)
        assert hull_store.load(path.stem) is not None  # recomputed and stored again


@pytest.mark.slow
def test_off_keeps_nothing_on_disk_and_a_stopped_decomposition_is_not_kept(store, monkeypatch):
    v, f = _ring()
    monkeypatch.setenv("ADSL_CACHE_DIR", "off")
    collision.convex_pieces(v, f)
    assert _files(store) == []
    monkeypatch.setenv("ADSL_CACHE_DIR", str(store.parent))
    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    monkeypatch.setattr(collision, "DECOMPOSE_SECONDS", 0.0)
    (_hull,) = collision.convex_pieces(v, f)  # stopped: the single hull, for this run only
    assert _files(store) == []


def test_the_key_changes_with_the_settings(monkeypatch):
    key = collision._stored_key("abc")
    monkeypatch.setattr(collision, "_SETTINGS", None)
    monkeypatch.setattr(collision, "MAX_HULLS", collision.MAX_HULLS + 1)
    assert collision._stored_key("abc") != key
