"""Convex decompositions kept on disk between processes.

A decomposition (CoACD) costs seconds per curved concave part, and the same
part comes back run after run: an agent edits one thing in a program and
runs it again, ``adsl run`` starts a fresh process every time. So each
result is written once under the user's cache directory, keyed by the part's
geometry and the decomposition's settings, and read back by any later
process instead of decomposing again.

Where: ``hulls`` under :func:`adsl.user_cache.cache_dir` (``~/.cache/adsl``;
``ADSL_CACHE_DIR=off`` keeps nothing on disk).
A file that cannot be read or does not hold valid hulls is ignored and
computed afresh; a directory that cannot be written costs only the speed.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from adsl.user_cache import cache_dir

__all__ = ["load", "store"]

MAX_FILE_BYTES = 8 << 20  # 16 hulls of 64 vertices are ~30 kB; anything far larger is not ours


def _path(key: str) -> Path | None:
    root = cache_dir("hulls")
    return None if root is None else root / key[:2] / f"{key}.npz"


def load(key: str) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """The hulls stored under ``key``, or None (absent, unreadable or not valid hulls)."""
    path = _path(key)
    try:
        if path is None or path.stat().st_size > MAX_FILE_BYTES:
            return None
        with np.load(path, allow_pickle=False) as data:
            count = int(data["count"])
            hulls = [(np.asarray(data[f"v{i}"], dtype=np.float64), np.asarray(data[f"f{i}"], dtype=np.int64))
                     for i in range(count)]  # fmt: skip
    except (OSError, KeyError, ValueError, TypeError):
        return None
    for v, f in hulls:
        if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.isfinite(v).all():
            return None
        if f.ndim != 2 or f.shape[1] != 3 or not len(f) or f.min() < 0 or f.max() >= len(v):
            return None
    return hulls or None


def store(key: str, hulls: list[tuple[np.ndarray, np.ndarray]]) -> None:
    """Write ``hulls`` under ``key`` atomically; any failure is silent (speed only)."""
    path = _path(key)
    if path is None:
        return
    arrays = {"count": np.array(len(hulls))}
    for i, (v, f) in enumerate(hulls):
        arrays[f"v{i}"], arrays[f"f{i}"] = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{key[:8]}-", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **arrays)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError:
        pass
