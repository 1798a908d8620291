"""Stored convex decompositions: reused across processes, never trusted blindly."""

from __future__ import annotations

import io
import zipfile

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


def _geometry(v, f) -> str:
    """The geometry hash collision.convex_pieces keys a part by."""
    import hashlib

    local = np.ascontiguousarray(v - v.min(axis=0))
    return hashlib.sha256(local.round(12).tobytes() + np.ascontiguousarray(f).tobytes()).hexdigest()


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
        assert hull_store.load(path.stem, geometry=_geometry(v, f)) is None
        assert not path.exists()  # dropped
        assert len(collision.convex_pieces(v, f)) == len(expected)
        assert hull_store.load(path.stem, geometry=_geometry(v, f)) is not None  # recomputed and stored again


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


def _stored(store, v, f):
    monkeypatch_free = collision.convex_pieces(v, f)
    (path,) = _files(store)
    return path, monkeypatch_free


def test_a_well_formed_planted_hull_far_away_is_not_used(store, monkeypatch):
    """A file that parses but holds another shape (1 km off) became the victim's collision geometry."""
    v, f = _ring()
    path, expected = _stored(store, v, f)
    far = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float) + 1000.0
    planted = {
        "count": np.array(2),
        "key": np.array(path.stem),
        "geometry": np.array(_geometry(v, f)),
        "v0": far,
        "f0": np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]),
        "v1": far,
        "f1": np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]),
    }
    for forged in (planted, dict(planted, key=np.array("0" * 64)), dict(planted, geometry=np.array("x"))):
        np.savez(path, **forged)
        monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
        got = collision.convex_pieces(v, f)
        top = max(p.max() for p, _ in got)
        assert top < 1.0, top  # the ring's own hulls, not the planted ones
        assert len(got) == len(expected)


def test_an_npz_header_declaring_a_huge_array_is_dropped_without_allocating(store, monkeypatch):
    import tracemalloc

    v, f = _ring()
    path, expected = _stored(store, v, f)
    header = {"descr": "<f8", "fortran_order": False, "shape": (10**9, 3)}
    member = io.BytesIO()
    np.lib.format.write_array_header_1_0(member, header)
    with zipfile.ZipFile(path) as z:
        members = {name: z.read(name) for name in z.namelist()}
    members["v0.npy"] = member.getvalue()  # a header with no data behind it
    with zipfile.ZipFile(path, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)
    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    tracemalloc.start()
    try:
        got = collision.convex_pieces(v, f)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(got) == len(expected) and peak < 200 << 20, peak


def test_the_store_is_capped_and_single_hulls_are_not_stored(store, monkeypatch):
    from adsl import Cone

    for k in range(3):  # convex parts: one hull each, nothing stored
        part = evaluate(Cone(0.1 + 0.01 * k, 0.0, height=0.2)).parts[0]
        collision.convex_pieces(part.vertices, part.faces)
    assert _files(store) == []
    v, f = _ring()
    path, _ = _stored(store, v, f)
    size = path.stat().st_size
    for i in range(5):  # more entries than the cap holds
        hull_store.store(f"{i:064x}", [(v[:4] * 0 + np.eye(4, 3), np.array([[0, 1, 2]]))] * 2)
    hull_store._evict(store, keep=store / "none", cap=3 * size)
    assert sum(p.stat().st_size for p in _files(store)) <= 3 * size
    assert len(_files(store)) >= 2
