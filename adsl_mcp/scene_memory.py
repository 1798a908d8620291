"""What an :class:`~adsl_mcp.app.App` keeps in memory about stored versions.

Three small tables: decoded scenes (LRU, bounded by count and by the bytes of
their arrays), the digest of each version's stored scene, and the folder of
each finished render by (scene digest, render key), so a version whose scene
is byte-identical to one already rendered gets that render's files linked in.
Version files never change, so no entry goes stale; the bounds keep a
long-running server's memory from growing with the versions it has seen.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from pathlib import Path
from typing import TYPE_CHECKING, Any

from adsl_mcp.render_files import content_digest

if TYPE_CHECKING:
    from adsl.scene import Scene

__all__ = ["SceneMemory", "SCENE_CACHE_COUNT", "SCENE_CACHE_BYTES", "DIGEST_CACHE_COUNT"]

SCENE_CACHE_COUNT = 32  # decoded scenes kept in memory ...
SCENE_CACHE_BYTES = 192 << 20  # ... and at most this many bytes of arrays between them
DIGEST_CACHE_COUNT = 4096  # scene digests and finished renders remembered for reuse across versions

Key = tuple[str, int]  # (asset id, version)


class SceneMemory:
    """Thread-safe; every method holds one lock for a few dictionary operations only."""

    def __init__(
        self,
        scene_count: int = SCENE_CACHE_COUNT,
        scene_bytes: int = SCENE_CACHE_BYTES,
        digest_count: int = DIGEST_CACHE_COUNT,
    ) -> None:
        self.scene_count, self.scene_bytes, self.digest_count = scene_count, scene_bytes, digest_count
        self._scenes: OrderedDict[Key, Scene] = OrderedDict()
        self._digests: dict[Key, str] = {}  # -> sha256 of the version's scene.adsl
        self._rendered: dict[tuple[str, str], Path] = {}  # (scene digest, render key) -> finished views folder
        self._lock = threading.Lock()

    def scenes(self) -> list[Key]:
        """The versions whose decoded scenes are kept, oldest first."""
        with self._lock:
            return list(self._scenes)

    def scene(self, key: Key) -> Scene | None:
        with self._lock:
            if key in self._scenes:
                self._scenes.move_to_end(key)
                return self._scenes[key]
        return None

    def remember(self, key: Key, scene: Scene) -> None:
        """Keep a decoded scene, newest last, within the count and the byte budget (the newest always stays)."""
        with self._lock:
            self._scenes[key] = scene
            self._scenes.move_to_end(key)
            while len(self._scenes) > 1 and (
                len(self._scenes) > self.scene_count or sum(map(_scene_bytes, self._scenes.values())) > self.scene_bytes
            ):
                self._scenes.popitem(last=False)

    def digest(self, key: Key, scene_file: Path) -> str:
        """Hash of a version's stored scene: versions with equal digests render identically."""
        with self._lock:
            digest = self._digests.get(key)
        if digest is None:
            digest = content_digest(scene_file.read_bytes())
            with self._lock:
                self._bounded_put(self._digests, key, digest)
        return digest

    def remember_digest(self, key: Key, digest: str) -> None:
        with self._lock:
            self._bounded_put(self._digests, key, digest)

    def rendered(self, content: tuple[str, str]) -> Path | None:
        """The folder of a finished render of this (scene digest, render key), if this process made one."""
        with self._lock:
            return self._rendered.get(content)

    def remember_render(self, content: tuple[str, str], folder: Path) -> None:
        with self._lock:
            self._bounded_put(self._rendered, content, folder)

    def _bounded_put(self, table: dict, key: Any, value: Any) -> None:
        table.pop(key, None)
        table[key] = value
        while len(table) > self.digest_count:
            del table[next(iter(table))]


def _scene_bytes(scene: Scene) -> int:
    return sum(p.vertices.nbytes + p.faces.nbytes for p in scene.parts)
