"""Convex decompositions kept on disk between processes.

A decomposition (CoACD) costs seconds per curved concave part, and the same
part comes back run after run: an agent edits one thing in a program and
runs it again, ``adsl run`` starts a fresh process every time. So each
result is written once under the user's cache directory, keyed by the part's
geometry and the decomposition's settings, and read back by any later
process instead of decomposing again.

Where: ``hulls`` under :func:`adsl.user_cache.private_dir` (``~/.cache/adsl``;
``ADSL_CACHE_DIR=off`` keeps nothing on disk).

What is read back becomes collision geometry, so a file is used only when
it holds its own key and the geometry's hash, its arrays' headers declare
shapes within the bounds hulls have (read before anything is allocated), and
its hulls lie in the part's box and span most of it. Anything else, a file
that cannot be read or an allocation that fails, drops the entry; it is
computed afresh. The store is capped in bytes (``ADSL_HULL_STORE_MB``, 64 by
default); past that the least recently used files go. A single hull is not
stored: it is the part's own hull, cheaper to recompute than to read.
"""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path

import numpy as np

from adsl.user_cache import private_dir, write_private

__all__ = ["load", "store"]

MAX_FILE_BYTES = 8 << 20  # 16 hulls of 64 vertices are ~30 kB; anything far larger is not ours
MAX_HULLS = 64  # hulls per file
MAX_HULL_ROWS = 4096  # vertices or faces of one hull
STORE_BYTES = int(float(os.environ.get("ADSL_HULL_STORE_MB", "64")) * (1 << 20))
_BOX_SLACK = 1e-6  # of the part's diagonal: hull vertices may stick out of its box by this much
_MIN_SPAN = 0.5  # the hulls together span at least this fraction of the part's box on each axis


def _path(key: str, create: bool = False) -> Path | None:
    if len(key) != 64 or not all(c in "0123456789abcdef" for c in key):
        return None
    root = private_dir("hulls", key[:2]) if create else _root_path(key)
    return None if root is None else root / f"{key}.npz"


def _root_path(key: str) -> Path | None:
    folder = private_dir("hulls")
    return None if folder is None else folder / key[:2]


def load(
    key: str, *, geometry: str = "", extent: np.ndarray | None = None
) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """The hulls stored under ``key``, or None (absent, unreadable, forged or not valid hulls).

    ``geometry`` is the hash of the part the hulls are for and ``extent`` the
    size of its box (the hulls are in its frame, the box's corner at the origin);
    a file that disagrees with either is dropped.
    """
    path = _path(key)
    if path is None:
        return None
    try:
        hulls = _read(path, key, geometry)
    except FileNotFoundError:
        return None
    except (OSError, KeyError, ValueError, TypeError, EOFError, zipfile.BadZipFile, MemoryError):
        hulls = None
    if hulls is None or not _valid(hulls, extent):
        _drop(path)
        return None
    try:
        os.utime(path)  # recently used: the store evicts by modification time
    except OSError:
        pass
    return hulls


def _read(path: Path, key: str, geometry: str) -> list[tuple[np.ndarray, np.ndarray]] | None:
    if path.stat().st_size > MAX_FILE_BYTES:
        return None
    with zipfile.ZipFile(path) as z:
        members = {info.filename: info for info in z.infolist()}
        if len(members) > 2 * MAX_HULLS + 3 or sum(i.file_size for i in members.values()) > MAX_FILE_BYTES:
            return None
        if str(_array(z, members, "key", (), "U")) != key or str(_array(z, members, "geometry", (), "U")) != geometry:
            return None  # another part's file, copied or renamed here
        count = int(_array(z, members, "count", (), "i"))
        if not 1 <= count <= MAX_HULLS:
            return None
        return [(_array(z, members, f"v{i}", (None, 3), "f").astype(np.float64),
                 _array(z, members, f"f{i}", (None, 3), "i").astype(np.int64)) for i in range(count)]  # fmt: skip


def _array(z: zipfile.ZipFile, members: dict, name: str, shape: tuple, kind: str) -> np.ndarray:
    """One array of the file, its header checked (shape, dtype, size) before its data is read."""
    info = members[f"{name}.npy"]
    with z.open(info) as fh:
        version = np.lib.format.read_magic(fh)
        read_header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        got, fortran, dtype = read_header(fh, max_header_size=1024)
        if dtype.kind != kind or dtype.hasobject or len(got) != len(shape) or fortran:
            raise ValueError(f"{name}: {dtype} {got}")
        if any(want is not None and n != want for n, want in zip(got, shape, strict=True)):
            raise ValueError(f"{name}: shape {got}")
        if any(n > MAX_HULL_ROWS for n in got) or int(np.prod(got, dtype=np.int64)) * dtype.itemsize > info.file_size:
            raise ValueError(f"{name}: {got} is larger than the file")
        data = fh.read(int(np.prod(got, dtype=np.int64)) * dtype.itemsize)
    return np.frombuffer(data, dtype=dtype).reshape(got)


def _valid(hulls: list[tuple[np.ndarray, np.ndarray]], extent: np.ndarray | None) -> bool:
    for v, f in hulls:
        if len(v) < 4 or not np.isfinite(v).all():
            return False
        if not len(f) or f.min() < 0 or f.max() >= len(v):
            return False
    if extent is None:
        return True
    extent = np.asarray(extent, dtype=np.float64)
    slack = _BOX_SLACK * float(np.linalg.norm(extent)) + 1e-12
    lo = np.min([v.min(axis=0) for v, _ in hulls], axis=0)
    hi = np.max([v.max(axis=0) for v, _ in hulls], axis=0)
    inside = (lo >= -slack).all() and (hi <= extent + slack).all()
    return bool(inside and (hi - lo >= _MIN_SPAN * extent - slack).all())


def store(key: str, hulls: list[tuple[np.ndarray, np.ndarray]], *, geometry: str = "") -> None:
    """Write ``hulls`` under ``key`` atomically, then keep the store within its cap;
    any failure is silent (speed only). A single hull is not stored."""
    if len(hulls) < 2 or len(hulls) > MAX_HULLS:
        return
    path = _path(key, create=True)
    if path is None:
        return
    arrays = {"count": np.array(len(hulls)), "key": np.array(key), "geometry": np.array(geometry)}
    for i, (v, f) in enumerate(hulls):
        arrays[f"v{i}"], arrays[f"f{i}"] = np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    try:
        write_private(path, buffer.getvalue())
        _evict(path.parent.parent, keep=path)
    except OSError:
        pass


def _evict(root: Path, keep: Path, cap: int | None = None) -> None:
    """Remove the least recently used files until the store is within ``cap`` bytes."""
    cap = STORE_BYTES if cap is None else cap
    files = []
    for sub in os.scandir(root):
        if sub.is_dir(follow_symlinks=False):
            for entry in os.scandir(sub.path):
                if entry.name.endswith(".npz") and entry.is_file(follow_symlinks=False):
                    info = entry.stat(follow_symlinks=False)
                    files.append((info.st_mtime, info.st_size, entry.path))
    total = sum(size for _, size, _ in files)
    for _, size, name in sorted(files):
        if total <= cap:
            break
        if name != str(keep):
            _drop(Path(name))
            total -= size


def _drop(path: Path) -> None:
    try:
        path.unlink()
    except OSError:
        pass
