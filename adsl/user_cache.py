"""Where adsl keeps files between processes, one folder per kind of file.

``$ADSL_CACHE_DIR/<name>`` (``ADSL_CACHE_DIR=off`` keeps nothing on disk),
else ``$XDG_CACHE_HOME/adsl/<name>``, else ``~/.cache/adsl/<name>``.

What is read back from there steers later runs (stored hulls become
collision geometry, the shader variant draws every render), so the folders
are private: created 0700, and refused when they are links, belong to
another user or can be written by others. Files go in through ``O_EXCL``
temporary files of random names and a rename, so a link planted in the folder
is never followed. Readers still check what they read: the folder guards
against other users, the checks against a damaged or stale file.
"""

from __future__ import annotations

import logging
import os
import stat
import tempfile
from pathlib import Path

__all__ = ["cache_dir", "private_dir", "write_private"]

log = logging.getLogger("adsl")


def cache_dir(name: str) -> Path | None:
    """The folder for ``name`` (not created here), or None when disabled."""
    root = os.environ.get("ADSL_CACHE_DIR")
    if root is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "adsl")
    elif root.strip().lower() in ("", "off", "0", "none"):
        return None
    return Path(root) / name


def private_dir(name: str, *parts: str) -> Path | None:
    """:func:`cache_dir` ``/ name / *parts``, created 0700 where missing, or None when
    disabled or when any of those folders is not safely ours (a link, another owner,
    writable by group or others)."""
    folder = cache_dir(name)
    if folder is None:
        return None
    chain = [folder.parent, folder]
    for part in parts:
        chain.append(chain[-1] / part)
    for path in chain:
        try:
            path.mkdir(mode=0o700, parents=path is chain[0], exist_ok=True)
            info = os.lstat(path)
        except OSError as exc:
            log.debug("cache folder %s unusable (%s)", path, exc)
            return None
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.geteuid() or info.st_mode & 0o022:
            log.warning("not using the cache folder %s: it is a link, another user's, or writable by others", path)
            return None
    return chain[-1]


def write_private(path: Path, data: bytes) -> None:
    """Write ``data`` at ``path`` (in a :func:`private_dir`) through a fresh ``O_EXCL``
    file of random name, then rename: readers see the old file or the whole new one, and
    a link planted at ``path`` or at any temporary name is replaced, never written through."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
