"""Atomic file output: an export either appears complete or not at all.

Every file is first written to a temporary name in its final directory (so
``os.replace`` is a same-filesystem rename) and renamed over the target only
once all its bytes are on disk. A multi-file export (OBJ + MTL, a URDF
bundle) writes every temporary first and renames them afterwards, so a
failure while producing any of them leaves no file behind.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Mapping

from adsl.atomic import temp_beside
from adsl.errors import DslTypeError, ExportError

__all__ = ["output_path", "publish_tree", "write_bundle", "write_files"]


def output_path(path, suffixes: tuple[str, ...], what: str) -> str:
    """Check an export target and return it as an absolute ``str``.

    ``suffixes`` are the accepted lower-case file endings (``(".glb",)``).
    Nothing is created here: directories appear only when files are written.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise DslTypeError(f"{what}: path must be a str or os.PathLike, got {type(path).__name__}")
    path = os.path.abspath(os.fspath(path))
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in suffixes:
        raise ExportError(f"{what}: path {path!r} has suffix {suffix or '(none)'!r}; use one of {', '.join(suffixes)}")
    if os.path.isdir(path):
        raise ExportError(f"{what}: path {path!r} is a directory; give a file name")
    return path


def write_files(files: Mapping[str, bytes]) -> list[str]:
    """Write ``{absolute path: bytes}`` so that either all appear or none do."""
    staged: list[tuple[str, str]] = []
    try:
        for path, data in files.items():
            os.makedirs(os.path.dirname(path), exist_ok=True)
            fd, tmp = temp_beside(path)
            staged.append((tmp, path))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
        for tmp, path in staged:
            os.replace(tmp, path)
    except BaseException:
        for tmp, _ in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise
    return [path for _, path in staged]


def publish_tree(staging: str, target: str, relpaths: list[str]) -> None:
    """Move files of a finished bundle from ``staging`` into ``target``.

    ``relpaths`` lists the files in the order they should appear; put the
    file that references the others (the URDF) last, so a reader never sees
    it before its meshes. ``staging`` must be on the same filesystem (make it
    with ``tempfile.mkdtemp(dir=target)``) and is removed afterwards.
    """
    try:
        for rel in relpaths:
            dest = os.path.join(target, rel)
            os.makedirs(os.path.dirname(dest), exist_ok=True)
            os.replace(os.path.join(staging, rel), dest)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def write_bundle(path: str, files: dict[str, bytes], check=None) -> None:
    """Write a bundle of ``files`` (path relative to ``path``'s folder -> bytes,
    the main file last) so that it appears complete or not at all.

    The files are staged in a hidden folder beside ``path``; ``check(staging)``
    (a linter) may refuse them by raising, and nothing is published then.
    """
    target = os.path.dirname(path)
    os.makedirs(target, exist_ok=True)
    staging = tempfile.mkdtemp(dir=target, prefix=f".{os.path.basename(path)}-")
    try:
        for rel, data in files.items():
            full = os.path.join(staging, rel)
            os.makedirs(os.path.dirname(full), exist_ok=True)
            with open(full, "wb") as fh:
                fh.write(data)
        if check is not None:
            check(staging)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    publish_tree(staging, target, list(files))
