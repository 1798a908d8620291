"""What the repository holds: source and small documentation images, never build
artefacts or binaries (a committed wheel once made up most of the packed history)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Pictures the README shows; nothing else binary belongs in the tree.
BINARY_ALLOWED = ("docs/*.png", "adsl/fonts/*.ttf")  # documentation images; the bundled font text_profile reads
MAX_BINARY_BYTES = 512 * 1024
# The largest text file is the vendored three.js (1.3 MB); a text file far past
# that is generated data, which the tests should build instead.
MAX_TEXT_BYTES = 2 * 1024 * 1024
BUILD_SUFFIXES = (".whl", ".egg", ".tar.gz", ".zip", ".so", ".pyc", ".o", ".a", ".glb", ".stl", ".npz", ".npy")


def _tracked_files() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the tracked files are unknown")
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True, check=True)
    # A file removed from the work tree but not yet from the index is not shipped.
    return [name for name in out.stdout.decode().split("\0") if name and (ROOT / name).is_file()]


def _is_binary(path: Path) -> bool:
    with path.open("rb") as f:
        return b"\0" in f.read(8192)


def test_no_build_artefacts_are_tracked():
    found = [name for name in _tracked_files() if name.endswith(BUILD_SUFFIXES)]
    assert not found, f"build artefacts are tracked (git rm them; pip installs tools): {found}"


def test_binaries_are_only_small_documentation_images():
    bad = []
    for name in _tracked_files():
        path = ROOT / name
        size = path.stat().st_size
        if _is_binary(path):
            if not any(Path(name).match(pattern) for pattern in BINARY_ALLOWED):
                bad.append(f"{name}: binary outside {BINARY_ALLOWED}")
            elif size > MAX_BINARY_BYTES:
                bad.append(f"{name}: {size} bytes, over {MAX_BINARY_BYTES}")
        elif size > MAX_TEXT_BYTES:
            bad.append(f"{name}: {size} bytes of text, over {MAX_TEXT_BYTES}")
    assert not bad, "files that do not belong in the repository:\n" + "\n".join(bad)
