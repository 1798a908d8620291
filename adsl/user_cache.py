"""Where adsl keeps files between processes, one folder per kind of file.

``$ADSL_CACHE_DIR/<name>`` (``ADSL_CACHE_DIR=off`` keeps nothing on disk),
else ``$XDG_CACHE_HOME/adsl/<name>``, else ``~/.cache/adsl/<name>``.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir"]


def cache_dir(name: str) -> Path | None:
    """The folder for ``name`` (not created here), or None when disabled."""
    root = os.environ.get("ADSL_CACHE_DIR")
    if root is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "adsl")
    elif root.strip().lower() in ("", "off", "0", "none"):
        return None
    return Path(root) / name
