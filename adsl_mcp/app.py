"""The application core behind the MCP tools and the ``adsl`` CLI.

``App`` holds the store, the sandbox and the caches, and does the work of
every tool as plain (blocking) methods, so they are testable without MCP and
shared by the CLI. Tools call them off the event loop.

Post-processing: default checks, ``check_constraints``, renders and exports
of a program's scene (untrusted data) run in worker processes
(:mod:`adsl_mcp.postpool`) with a time budget, a memory limit and crash
containment, never in this process.

Caching: each stored version's Scene is decoded once (LRU in memory, bounded
by bytes); every
render and export is written once into the version's directory and served
from there afterwards (per-key locks stop two concurrent calls from doing the
same work twice in one process; atomic writes make it safe across processes).
A version whose scene is byte-identical to one already rendered in this
process (a re-run with unchanged geometry) gets that render's files linked in
instead of rendering again.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import threading
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from adsl.choices import RENDER_MODES
from adsl_mcp.composite import composite_png
from adsl_mcp.config import ServerConfig
from adsl_mcp.edits import apply_edits
from adsl_mcp.errors import UserError
from adsl_mcp.models import ErrorInfo
from adsl_mcp.postpool import pool_size
from adsl_mcp.store import Store, VersionRecord, atomic_write

if TYPE_CHECKING:
    from adsl.scene import Scene

log = logging.getLogger("adsl_mcp")

__all__ = ["App", "Execution", "Rendered", "Exported", "UserError", "EXPORT_FORMATS", "apply_edits"]

EXPORT_FORMATS = ("glb", "obj", "stl", "ply", "urdf", "mjcf")
BUNDLE_FORMATS = {"urdf": "robot.urdf", "mjcf": "robot.xml"}  # directories: the main file, meshes, sidecar
MIME = {
    ".glb": "model/gltf-binary", ".obj": "model/obj", ".stl": "model/stl", ".ply": "application/ply",
    ".urdf": "application/xml", ".png": "image/png", ".json": "application/json", ".py": "text/x-python",
    ".mtl": "text/plain", ".dae": "model/vnd.collada+xml", ".xml": "application/xml",
}
SCENE_CACHE_COUNT = 32  # decoded scenes kept in memory ...
SCENE_CACHE_BYTES = 192 << 20  # ... and at most this many bytes of arrays between them
DIGEST_CACHE_COUNT = 4096  # scene digests and finished renders remembered for reuse across versions
STANDARD_VIEWS = dict(views=8, elevation=15.0, size=512, mode="shaded")

# Sandbox failures that say nothing about the program itself.
INFRASTRUCTURE_ERRORS = ("SandboxUnavailable", "SandboxError")

Progress = Callable[[float, str], None]


@dataclass
class Execution:
    """A program run and the version it was stored as."""

    record: VersionRecord
    error: ErrorInfo | None
    stdout: str
    seconds: float
    scene: Scene | None = None
    report: dict | None = None
    layers: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass
class Rendered:
    files: list[Path]  # one PNG per view
    composite: Path | None
    azimuths: list[float]
    legend: dict[str, tuple[int, int, int]] | None
    key: str
    joint_values: dict[str, float] = field(default_factory=dict)  # the pose, by full joint name


@dataclass
class Exported:
    format: str
    files: list[Path]  # main file first
    root: Path  # directory the files are relative to


def _key(**params: Any) -> str:
    blob = json.dumps(params, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


class App:
    """Store + sandbox + caches; one per server process."""

    def __init__(self, config: ServerConfig | None = None, store: Store | None = None, post=None):
        """``post``: a :class:`~adsl_mcp.postpool.PostPool` already started (the
        CLI starts its workers before it imports this module); made on first use otherwise."""
        self.config = config or ServerConfig()
        self.store = store or Store(self.config.workspace)
        self._sandbox = None
        self._sandbox_lock = threading.Lock()
        self._post = post
        self._scenes: OrderedDict[tuple[str, int], Scene] = OrderedDict()
        self._scenes_lock = threading.Lock()
        self._digests: dict[tuple[str, int], str] = {}  # (asset, version) -> scene.adsl sha256
        self._rendered: dict[tuple[str, str], Path] = {}  # (scene digest, render key) -> finished views folder
        self._locks: dict[str, threading.Lock] = {}
        self._locks_guard = threading.Lock()

    # -- lifecycle -------------------------------------------------------
    @property
    def sandbox(self):
        with self._sandbox_lock:
            if self._sandbox is None:
                from adsl_mcp.sandbox import Sandbox

                self._sandbox = Sandbox(sandbox_config(self.config))
            return self._sandbox

    @property
    def post(self):
        """The post-processing worker pool (workers start on first use)."""
        with self._sandbox_lock:
            if self._post is None:
                from adsl_mcp.postpool import PostPool

                self._post = PostPool(pool_size())
            return self._post

    def warm_up(self) -> None:
        """Start the sandbox and one post-processing worker in the background, so the first program runs fast."""
        def start() -> None:
            try:
                _ = self.sandbox  # the property starts the zygote
            except Exception:  # reported again, with context, on first use
                log.exception("sandbox start-up failed")
            try:
                self.post.warm_up()
            except Exception:
                log.exception("post-processing worker start-up failed")

        threading.Thread(target=start, name="adsl-warm-up", daemon=True).start()

    def close(self) -> None:
        with self._sandbox_lock:
            if self._sandbox is not None:
                self._sandbox.close()
                self._sandbox = None
            if self._post is not None:
                self._post.close()
                self._post = None

    def _lock(self, key: str) -> threading.Lock:
        with self._locks_guard:
            return self._locks.setdefault(key, threading.Lock())

    # -- running programs --------------------------------------------------
    def check_source(self, source: str) -> None:
        if not isinstance(source, str) or not source.strip():
            raise UserError("source is empty: pass an aDSL program that assigns `scene`")
        if len(source) > self.config.max_source_chars:
            raise UserError(
                f"source is {len(source)} characters, over the limit of {self.config.max_source_chars}; "
                "split repeated geometry into loops or helper functions"
            )

    def record_run(
        self, source: str, result: Any, *, asset_id: str | None, name: str | None,
        parent: int | None = None, progress: Progress | None = None,
    ) -> Execution:
        """Check and store a finished ``SandboxRun`` as a new version (blocking)."""
        error = _error_info(result.error) if not result.ok else None
        if error is not None and error.type in INFRASTRUCTURE_ERRORS:
            # Not the program's fault: store nothing, tell the caller what is wrong.
            raise UserError(f"{error.type}: {error.message}. Nothing was stored."
                            + (f" {error.hint}" if error.hint else ""))
        scene = result.scene if result.ok else None
        if result.ok and scene is None:
            error = ErrorInfo(type="NoScene", message="the program finished without assigning `scene`",
                              hint="end the program with `scene = <your root asset>`")
        good = error is None  # ran and produced a scene
        report = None
        files: dict[str, bytes | str] = {}
        if good:
            if progress:
                progress(0.5, "running default checks")
            files["scene.adsl"] = scene.to_bytes()
            digest = _content_digest(files["scene.adsl"])
            report = self._default_report(digest, scene_bytes=files["scene.adsl"])
            if report is not None:
                files["report.json"] = json.dumps(report, indent=1)
        layers = list(getattr(result, "layers", []) or [])
        files["run.json"] = json.dumps({"stdout": result.stdout or "", "seconds": result.seconds,
                                        "error": error.model_dump() if error else None, "layers": layers}, indent=1)
        rec = self.store.add_version(
            source, asset_id=asset_id, name=name or (scene.label if good and scene.label else None),
            parent=parent, status="ok" if good else "failed", files=files,
            error_type=error.type if error else None, error_message=error.message if error else None,
            checks_passed=report["passed"] if report else None, check_summary=report["summary"] if report else None,
            seconds=float(result.seconds or 0.0), parts=len(scene.parts) if good else 0,
            triangles=scene.triangle_count if good else 0,
        )
        if good:
            self._remember(rec.asset_id, rec.version, scene)
            with self._scenes_lock:  # the bytes are in hand: no need to read the file back to hash it
                _bounded_put(self._digests, (rec.asset_id, rec.version), digest)
        return Execution(rec, error, result.stdout or "", float(result.seconds or 0.0),
                         scene if good else None, report, layers)

    def run(self, source: str, *, asset_id: str | None = None, name: str | None = None,
            parent: int | None = None, progress: Progress | None = None) -> Execution:
        """Run ``source`` in the sandbox and store it (blocking; used by the CLI)."""
        self.check_source(source)
        if asset_id is not None:
            self.store.get_asset(asset_id)
        if progress:
            progress(0.0, "running program in the sandbox")
        result = self.sandbox.run(source)
        return self.record_run(source, result, asset_id=asset_id, name=name, parent=parent, progress=progress)

    # -- stored versions ---------------------------------------------------
    def ok_version(self, asset_id: str, version: int | None = None) -> VersionRecord:
        """The version, which must have run successfully."""
        rec = self.store.get_version(asset_id, version)
        if rec.ok:
            return rec
        ok = [v.version for v in self.store.versions(asset_id) if v.ok]
        alt = f" Its last working version is {ok[-1]}." if ok else " It has no working version yet."
        raise UserError(
            f"asset {asset_id!r} version {rec.version} failed ({rec.error_type}: {rec.error_message}), "
            f"so it has no geometry.{alt} Fix it with edit_program or run_program, or pass version=."
        )

    def scene(self, asset_id: str, version: int | None = None) -> Scene:
        rec = self.ok_version(asset_id, version)
        key = (rec.asset_id, rec.version)
        with self._scenes_lock:
            if key in self._scenes:
                self._scenes.move_to_end(key)
                return self._scenes[key]
        with self._lock(f"scene:{key}"):
            with self._scenes_lock:
                if key in self._scenes:
                    return self._scenes[key]
            from adsl.scene import Scene

            scene = Scene.load(self.store.artifact_path(*key, "scene.adsl"))
            self._remember(*key, scene)
            return scene

    def _remember(self, asset_id: str, version: int, scene: Scene) -> None:
        """Keep decoded scenes, newest last, within a count and a byte budget."""
        with self._scenes_lock:
            self._scenes[(asset_id, version)] = scene
            self._scenes.move_to_end((asset_id, version))
            while len(self._scenes) > 1 and (
                len(self._scenes) > SCENE_CACHE_COUNT
                or sum(map(_scene_bytes, self._scenes.values())) > SCENE_CACHE_BYTES
            ):
                self._scenes.popitem(last=False)

    def _scene_file(self, rec: VersionRecord) -> dict:
        """How a worker finds a stored version's scene: its digest and file."""
        return dict(digest=self._scene_digest(rec.asset_id, rec.version),
                    scene_path=self.store.artifact_path(rec.asset_id, rec.version, "scene.adsl"))

    def _default_report(self, digest: str, *, scene_bytes: bytes = b"", scene_path: Path | None = None) -> dict | None:
        """The default checks' report, from a worker; a stopped worker yields a failed report saying why."""
        from adsl_mcp.postpool import PostProcessFailed

        try:
            return self.post.call("default_checks", digest=digest, scene_bytes=scene_bytes, scene_path=scene_path)
        except PostProcessFailed as exc:
            return _unfinished_report(str(exc))
        except Exception as exc:  # a checker bug must not lose the program's result, nor pass it unchecked
            log.exception("default checks crashed; storing the version with a failed report")
            return _unfinished_report(f"the default checks failed ({type(exc).__name__}), so this version is "
                                      "unchecked; the server's log has the details")

    def report(self, asset_id: str, version: int | None = None) -> dict:
        rec = self.ok_version(asset_id, version)
        data = self.store.read_json(rec.asset_id, rec.version, "report.json")
        if data is None:  # stored by an older build, or the checker crashed then
            data = self._default_report(**self._scene_file(rec))
            if data is None:
                raise UserError("the default checks failed on this version (see the server log)")
            self.store.write_artifact(rec.asset_id, rec.version, "report.json", json.dumps(data, indent=1))
        return data

    # -- rendering ---------------------------------------------------------
    def render(
        self, asset_id: str, version: int | None = None, *, views: int = 8, elevation: float = 15.0,
        size: int = 512, mode: str = "shaded", joint_values: Mapping[str, float] | None = None,
        highlight: Sequence[str] | None = None, composite: bool = True, frame: str | None = None,
    ) -> Rendered:
        """Render (or fetch the cached) views of a stored version (``frame``: zoom onto a selector)."""
        rec = self.ok_version(asset_id, version)
        if mode not in RENDER_MODES:
            raise UserError(f"mode must be one of {', '.join(RENDER_MODES)}; got {mode!r}")
        scene = self.scene(rec.asset_id, rec.version)
        joint_values = scene.resolve_joint_values(joint_values or {})
        highlight = list(highlight or [])
        params = dict(views=views, elevation=float(elevation), size=size, mode=mode,
                      joint_values=joint_values, highlight=highlight)
        if frame:
            params["frame"] = frame  # only when set: the keys of earlier renders stay valid
        key = "std" if params == dict(STANDARD_VIEWS, joint_values={}, highlight=[]) else _key(**params)
        folder = self.store.artifact_path(rec.asset_id, rec.version, "views" if key == "std" else f"views/{key}")
        meta_path = folder / "meta.json"
        with self._lock(f"render:{rec.asset_id}:{rec.version}:{key}"):
            meta = json.loads(meta_path.read_text()) if meta_path.exists() else None
            content = None if meta else (self._scene_digest(rec.asset_id, rec.version), key)
            if meta is None:
                meta = self._reuse_render(content, folder)
            if meta is None:
                meta = self.post.call("render", **self._scene_file(rec), folder=str(folder), composite=composite,
                                      params=dict(views=views, elevation=float(elevation), size=size, mode=mode,
                                                  joint_values=joint_values or None, highlight=highlight or None,
                                                  frame=frame or None))
                atomic_write(meta_path, json.dumps(meta))
            comp = folder / "composite.png"
            if composite and not comp.exists():  # views rendered earlier without one: from our own PNGs
                atomic_write(comp, composite_png(None, folder, meta["count"], meta.get("legend")))
            if content is not None:
                with self._scenes_lock:
                    _bounded_put(self._rendered, content, folder)
        legend = {k: tuple(v) for k, v in meta["legend"].items()} if meta.get("legend") else None
        return Rendered([folder / f"{i}.png" for i in range(meta["count"])], comp if composite else None,
                        meta["azimuths"], legend, key, joint_values)

    def _scene_digest(self, asset_id: str, version: int) -> str:
        """Hash of a version's stored scene content: versions with equal digests render identically."""
        key = (asset_id, version)
        with self._scenes_lock:
            digest = self._digests.get(key)
        if digest is None:
            digest = _content_digest(self.store.artifact_path(asset_id, version, "scene.adsl").read_bytes())
            with self._scenes_lock:
                _bounded_put(self._digests, key, digest)
        return digest

    def _reuse_render(self, content: tuple[str, str], folder: Path) -> dict | None:
        """Link the finished views of another version with the same scene into ``folder``.

        Agents often re-run a program whose geometry did not change (an edit to a
        print, a comment, a name, or the same source again); its images are the
        same, so the GL render and PNG encoding are skipped. Version files are
        immutable, so hard links are safe; meta.json is written last, as the
        marker that the folder is complete.
        """
        with self._scenes_lock:
            donor = self._rendered.get(content)
        if donor is None or donor == folder:
            return None
        try:
            meta = json.loads((donor / "meta.json").read_text())
            names = [f"{i}.png" for i in range(meta["count"])]
            if (donor / "composite.png").exists():
                names.append("composite.png")
            folder.mkdir(parents=True, exist_ok=True)
            for name in names:
                _link_or_copy(donor / name, folder / name)
        except (OSError, ValueError, KeyError):  # the donor went away or is damaged: render afresh
            log.debug("could not reuse the render in %s", donor, exc_info=True)
            return None
        atomic_write(folder / "meta.json", json.dumps(meta))
        return meta

    # -- checks --------------------------------------------------------------
    def check(self, asset_id: str, constraints: list[dict], version: int | None = None,
              defaults: bool = False) -> dict:
        rec = self.ok_version(asset_id, version)
        try:
            constraints = json.loads(json.dumps(constraints, default=_plain))
        except (TypeError, ValueError) as exc:
            raise UserError(f"constraints are invalid: {exc}. Pass a list of constraint objects (JSON).") from exc
        return self.post.call("check", **self._scene_file(rec), constraints=constraints, defaults=bool(defaults))

    # -- exports -------------------------------------------------------------
    def export(self, asset_id: str, fmt: str, version: int | None = None, collision: str = "auto") -> Exported:
        """``collision`` (URDF/MJCF only): ``auto`` exact primitives else convex pieces,
        ``convex`` or ``mesh`` (one hull-colliding mesh per link)."""
        from adsl.export.collision import COLLISION_MODES

        fmt = fmt.lower().lstrip(".")
        if fmt not in EXPORT_FORMATS:
            raise UserError(f"format must be one of {', '.join(EXPORT_FORMATS)}; got {fmt!r}")
        if collision not in COLLISION_MODES:
            raise UserError(f"collision must be one of {', '.join(COLLISION_MODES)}; got {collision!r}")
        rec = self.ok_version(asset_id, version)
        exports = self.store.artifact_path(rec.asset_id, rec.version, "exports")
        lock = f"export:{rec.asset_id}:{rec.version}:{fmt}:{collision}"
        with self._lock(lock):
            if fmt in BUNDLE_FORMATS:
                main = BUNDLE_FORMATS[fmt]
                root = exports / (fmt if collision == "auto" else f"{fmt}-{collision}")
                if not (root / main).exists():
                    self._export(rec, fmt, root, main=main, collision=collision)
                files = sorted(p for p in root.rglob("*") if p.is_file())
                # the main file first, then its sidecar JSON beside it, then the meshes
                files.sort(key=lambda p: (p.name != main, p.parent != root))
                return Exported(fmt, files, root)
            target = exports / f"scene.{fmt}"
            if not target.exists():
                self._export(rec, fmt, target)
            # OBJ colours live in a material library written beside it.
            companions = [target.with_suffix(".mtl")] if fmt == "obj" else []
            return Exported(fmt, [target, *(p for p in companions if p.exists())], exports)

    def _export(self, rec: VersionRecord, fmt: str, target: Path, **options: str) -> None:
        """Write the export in a worker, atomically (a file, or a bundle directory)."""
        self.post.call("export", **self._scene_file(rec), format=fmt, target=str(target), options=options)


def _bounded_put(table: dict, key: Any, value: Any, limit: int = DIGEST_CACHE_COUNT) -> None:
    """Insert into a small in-memory index, dropping the oldest entries past ``limit``."""
    table.pop(key, None)
    table[key] = value
    while len(table) > limit:
        del table[next(iter(table))]


def _content_digest(data: bytes) -> str:
    """SHA-256 of a scene file: ``Scene.to_bytes`` is deterministic (fixed zip
    timestamps), so equal scenes have equal files."""
    return hashlib.sha256(data).hexdigest()


def _link_or_copy(src: Path, dst: Path) -> None:
    """Hard-link ``src`` to ``dst`` (replacing it), copying where links are not possible."""
    tmp = dst.with_name(f".{dst.name}.{os.getpid()}.{threading.get_ident()}.tmp")
    try:
        os.link(src, tmp)
    except OSError:
        shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


def _scene_bytes(scene: Scene) -> int:
    return sum(p.vertices.nbytes + p.faces.nbytes for p in scene.parts)


def _plain(value: Any) -> Any:
    """JSON form of a constraint model (the CLI and agents may pass pydantic objects)."""
    if hasattr(value, "model_dump"):
        return value.model_dump(mode="json", exclude_none=True)
    raise TypeError(f"{type(value).__name__} is not a constraint object")


def _unfinished_report(why: str) -> dict:
    """A failed report for default checks that were stopped: nothing unchecked passes."""
    from adsl.checks.schema import Report, Verdict

    return Report.from_verdicts([Verdict(
        id="default:unfinished", kind="budget", passed=False, severity="error", message=why,
        hint="The program ran; only its checks were stopped. Simplify the scene and run it again.",
    )]).model_dump(mode="json")


def _error_info(error: Any) -> ErrorInfo:
    if error is None:
        return ErrorInfo(type="Error", message="the program failed without an error report")
    data = error.model_dump() if hasattr(error, "model_dump") else dict(error)
    return ErrorInfo(type=data.get("type") or "Error", message=data.get("message") or "",
                     line=data.get("line"), code=data.get("code"), hint=data.get("hint"))


def limits_problem(config: ServerConfig) -> str | None:
    """Why the configured sandbox limits are invalid, or None when they are fine."""
    from pydantic import ValidationError

    try:
        sandbox_config(config)
    except ValidationError as exc:
        return "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
    except ValueError as exc:
        return str(exc)
    return None


def sandbox_config(config: ServerConfig):
    """The sandbox's config: our explicit settings over its environment defaults."""
    from adsl_mcp.sandbox import SandboxConfig

    return SandboxConfig.from_env(
        timeout=config.timeout, workers=config.workers, unsafe_no_sandbox=config.unsafe_no_sandbox or None,
        bubblewrap=config.bubblewrap,
        memory=None if config.memory_mb is None else int(config.memory_mb) << 20,
        max_output=config.max_output, max_parts=config.max_parts, max_triangles=config.max_triangles,
    )
