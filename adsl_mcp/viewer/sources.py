"""Where the viewer's scenes come from: one in-memory scene, or a stored asset.

A source answers two questions, both cheap after the first call: which
versions exist, and the viewer manifest of one of them. A stored asset is
read through the server's ``App``: its decoded-scene cache, and the GLB
export a post-processing worker wrote once per version (geometry code never
runs on program data in the server process).
"""

from __future__ import annotations

import abc
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from adsl.scene import Scene

from .manifest import viewer_manifest

__all__ = ["SceneSource", "StaticSource", "StoreSource", "GlbSource", "ViewerError"]


class ViewerError(Exception):
    """A request the viewer cannot serve; ``status`` is the HTTP status to send."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


class SceneSource(abc.ABC):
    """What the viewer serves: an asset id, its versions, and the manifest and GLB of each."""

    asset_id: str
    is_glb = False  # True: the page loads the GLB itself (no manifest)
    grows = False  # True: new versions can appear while a page is open (the page then follows the latest)

    @abc.abstractmethod
    def versions(self) -> list[dict[str, Any]]:
        """The asset's versions, newest last (empty for a single scene)."""

    @abc.abstractmethod
    def manifest(self, version: int | None = None) -> dict[str, Any]:
        """The viewer manifest of one version (the latest when None)."""

    @abc.abstractmethod
    def glb(self, version: int | None = None) -> bytes:
        """The binary glTF of one version (the latest when None)."""


_POOL: list = []  # the post-processing pool of a process that serves single scenes (adsl view FILE)


def _glb_of(scene: Scene) -> bytes:
    """A single scene's GLB, written by a post-processing worker like every export."""
    import atexit
    import hashlib
    import tempfile

    from adsl_mcp.postpool import PostPool

    with _CACHE_LOCK:
        if not _POOL:
            _POOL.append(PostPool(1))
            atexit.register(_POOL[0].close)
    data = scene.to_bytes()
    with tempfile.TemporaryDirectory(prefix="adsl-view-") as tmp:
        target = Path(tmp, "scene.glb")
        _POOL[0].call(
            "export",
            digest=hashlib.sha256(data).hexdigest(),
            scene_bytes=data,
            format="glb",
            target=str(target),
            options={},
        )
        return target.read_bytes()


class StaticSource(SceneSource):
    """A single scene (a file given on the command line, or a test scene)."""

    def __init__(self, scene: Scene, asset_id: str = "scene"):
        self.scene = scene
        self.asset_id = asset_id
        self._manifest: dict[str, Any] | None = None

    def versions(self) -> list[dict[str, Any]]:
        return []

    def manifest(self, version: int | None = None) -> dict[str, Any]:
        if version is not None:
            raise ViewerError(f"{self.asset_id!r} is a single scene with no versions; drop ?version={version}")
        if self._manifest is None:
            self._manifest = viewer_manifest(self.scene, asset_id=self.asset_id)
        return self._manifest

    def glb(self, version: int | None = None) -> bytes:
        self.manifest(version)  # same version check
        return _glb_of(self.scene)


class GlbSource(SceneSource):
    """A ``.glb`` file: served as it is; the page reads links and joints from
    aDSL's node extras, and shows any other glTF as rigid parts."""

    is_glb = True

    def __init__(self, path: Path, asset_id: str = "model"):
        self.path = Path(path)
        self.asset_id = asset_id
        with self.path.open("rb") as fh:  # the magic number only, not the whole model
            head = fh.read(4)
        if head != b"glTF":
            raise ViewerError(f"{self.path} is not a binary glTF file (it starts with {head!r}, not b'glTF')")

    def versions(self) -> list[dict[str, Any]]:
        return []

    def manifest(self, version: int | None = None) -> dict[str, Any]:
        raise ViewerError(
            f"{self.asset_id!r} is a GLB file; the page reads asset.glb instead of a manifest", status=404
        )

    def glb(self, version: int | None = None) -> bytes:
        if version is not None:
            raise ViewerError(f"{self.asset_id!r} is a single GLB file with no versions; drop ?version={version}")
        return self.path.read_bytes()


# Stored versions are immutable, so their manifests can be cached by key for
# as long as memory allows; a small LRU keeps the big mesh payloads bounded.
_CACHE: OrderedDict[tuple, dict[str, Any]] = OrderedDict()
_CACHE_SIZE = 8
_CACHE_LOCK = threading.Lock()


class StoreSource(SceneSource):
    """One stored asset, with its version history, read through an :class:`adsl_mcp.app.App`."""

    grows = True

    def __init__(self, app, asset_id: str):
        from adsl_mcp.store import UnknownAssetError

        if not hasattr(app, "export"):
            raise TypeError(f"StoreSource reads through the server App, got {type(app).__name__}")
        self.app = app
        self.store = store = app.store
        self.asset_id = asset_id
        try:
            self.record = store.get_asset(asset_id)
        except (UnknownAssetError, ValueError) as exc:
            raise ViewerError(str(exc), status=404) from None

    def versions(self) -> list[dict[str, Any]]:
        return [
            {"version": v.version, "status": v.status, "created": v.created} for v in self.store.versions(self.asset_id)
        ]

    def latest_ok(self, history: list[dict[str, Any]] | None = None) -> int:
        ok = [v["version"] for v in (history or self.versions()) if v["status"] == "ok"]
        if not ok:
            raise ViewerError(
                f"asset {self.asset_id!r} has no version that ran successfully; "
                "fix the program with edit_program or run_program first",
                status=404,
            )
        return ok[-1]

    def _scene(self, version: int) -> Scene:
        if not self.store.artifact_path(self.asset_id, version, "scene.adsl").exists():
            raise ViewerError(f"version {version} of {self.asset_id!r} has no stored scene", status=404)
        return self.app.scene(self.asset_id, version)

    def glb(self, version: int | None = None) -> bytes:
        """The version's ``scene.glb`` export (made by a worker on first request, then reused)."""
        from adsl_mcp.errors import UserError
        from adsl_mcp.postpool import PostProcessFailed
        from adsl_mcp.requests import ExportRequest

        version = self._ok_version(version)
        try:
            exported = self.app.export(ExportRequest(asset_id=self.asset_id, version=version, format="glb"))
        except PostProcessFailed as exc:
            raise ViewerError(str(exc), status=503) from None
        except UserError as exc:
            raise ViewerError(str(exc), status=404) from None
        return exported.files[0].read_bytes()

    def _ok_version(self, version: int | None) -> int:
        from adsl_mcp.store import UnknownVersionError

        if version is None:
            version = self.latest_ok()
        try:
            record = self.store.get_version(self.asset_id, version)
        except UnknownVersionError as exc:
            raise ViewerError(str(exc), status=404) from None
        if not record.ok:
            raise ViewerError(
                f"version {version} of {self.asset_id!r} failed to run ({record.error_type}: "
                f"{record.error_message}); pick a version marked ok",
                status=404,
            )
        return version

    def manifest(self, version: int | None = None) -> dict[str, Any]:
        history = self.versions()  # once: it picks the latest and goes out with the manifest
        version = self._ok_version(self.latest_ok(history) if version is None else version)
        key = (str(self.store.root), self.asset_id, version)
        with _CACHE_LOCK:
            cached = _CACHE.get(key)
            if cached is not None:
                _CACHE.move_to_end(key)
        if cached is None:
            cached = viewer_manifest(self._scene(version), asset_id=self.asset_id, version=version)
            with _CACHE_LOCK:
                _CACHE[key] = cached
                while len(_CACHE) > _CACHE_SIZE:
                    _CACHE.popitem(last=False)
        # the history grows, so it is attached fresh on every request
        return {**cached, "versions": history}
