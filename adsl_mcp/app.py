"""The application core behind the MCP tools and the ``adsl`` CLI.

``App`` holds the store, the sandbox and the caches, and does the work of
every tool as plain (blocking) methods, so they are testable without MCP and
shared by the CLI. Tools call them off the event loop.

Post-processing: default checks, ``check_constraints``, renders and exports
of a program's scene (untrusted data) run in worker processes
(:mod:`adsl_mcp.postpool`) with a time budget, a memory limit and crash
containment, never in this process.

Caching: each stored version's Scene is decoded once (in memory, bounded:
:mod:`adsl_mcp.scene_memory`); every render and export is written once into the version's directory and served
from there afterwards (per-key locks stop two concurrent calls from doing the
same work twice in one process; atomic writes make it safe across processes).
A version whose scene is byte-identical to one already rendered in this
process (a re-run with unchanged geometry) gets that render's files linked in
instead of rendering again.
"""

from __future__ import annotations

import json
import logging
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from adsl.choices import EXPORT_FORMATS
from adsl_mcp.composite import composite_png
from adsl_mcp.config import ServerConfig
from adsl_mcp.edits import apply_edits
from adsl_mcp.errors import UserError
from adsl_mcp.host_pictures import decode_pictures, picture_files, stored_pictures
from adsl_mcp.models import ErrorInfo
from adsl_mcp.postpool import pool_size
from adsl_mcp.render_files import Rendered, content_digest, link_render, render_key
from adsl_mcp.requests import STANDARD_RENDER, CheckRequest, ExportRequest, RenderRequest, RunRequest
from adsl_mcp.runs import (
    INFRASTRUCTURE_ERRORS,
    RUN_STEPS,
    Execution,
    Progress,
    error_info,
    limits_problem,
    sandbox_config,
)
from adsl_mcp.scene_memory import SceneMemory
from adsl_mcp.session_slots import SessionSlots
from adsl_mcp.store import Store, VersionRecord, atomic_write

if TYPE_CHECKING:
    from adsl.scene import Scene

log = logging.getLogger("adsl_mcp")

__all__ = [
    "App",
    "Execution",
    "Rendered",
    "Exported",
    "UserError",
    "EXPORT_FORMATS",
    "RUN_STEPS",
    "apply_edits",
    "limits_problem",
    "sandbox_config",
    "RunRequest",
    "RenderRequest",
    "CheckRequest",
    "ExportRequest",
]

BUNDLE_FORMATS = {
    "urdf": "robot.urdf",
    "mjcf": "robot.xml",
    "usd": "robot.usdc",
}  # directories: the main file, meshes, sidecar
MIME = {
    ".glb": "model/gltf-binary",
    ".obj": "model/obj",
    ".stl": "model/stl",
    ".ply": "application/ply",
    ".urdf": "application/xml",
    ".png": "image/png",
    ".json": "application/json",
    ".py": "text/x-python",
    ".mtl": "text/plain",
    ".dae": "model/vnd.collada+xml",
    ".xml": "application/xml",
    ".usda": "model/vnd.usda",
    ".usdc": "application/octet-stream",  # binary USD crate: IANA registers only the text form, usda
}


@dataclass
class Exported:
    format: str
    files: list[Path]  # main file first
    root: Path  # directory the files are relative to


class App:
    """Store + sandbox + caches; one per server process."""

    def __init__(
        self,
        config: ServerConfig | None = None,
        store: Store | None = None,
        post=None,
        *,
        sandbox=None,
        principal: str | None = None,
    ):
        """``post``: a :class:`~adsl_mcp.postpool.PostPool` already started (the
        CLI starts its workers before it imports this module); made on first use otherwise.
        ``sandbox``: one shared with other apps. ``principal``: the user this app's store
        belongs to in multi-user mode (:mod:`adsl_mcp.principals`)."""
        self.config = config or ServerConfig()
        self.store = store or Store(self.config.workspace)
        self.principal = principal
        self._sandbox = sandbox
        self._sandbox_lock = threading.Lock()
        self._post = post
        self.memory = SceneMemory()  # decoded scenes, scene digests, finished renders
        self._locks: dict[str, threading.Lock] = {}
        self._locks_guard = threading.Lock()
        self.slots = SessionSlots(self.config.session_post_calls)  # per-session cap on post-processing calls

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
        self,
        source: str,
        result: Any,
        *,
        asset_id: str | None,
        name: str | None,
        parent: int | None = None,
        progress: Progress | None = None,
        pictures: dict | None = None,
    ) -> Execution:
        """Check and store a finished ``SandboxRun`` as a new version (blocking);
        ``pictures`` (name -> RGBA array) are stored with it for later runs."""
        error = error_info(result.error) if not result.ok else None
        if error is not None and error.type in INFRASTRUCTURE_ERRORS:
            # Not the program's fault: store nothing, tell the caller what is wrong.
            raise UserError(
                f"{error.type}: {error.message}. Nothing was stored." + (f" {error.hint}" if error.hint else "")
            )
        scene = result.scene if result.ok else None
        if result.ok and scene is None:
            error = ErrorInfo(
                type="NoScene",
                message="the program finished without assigning `scene`",
                hint="end the program with `scene = <your root asset>`",
            )
        good = error is None  # ran and produced a scene
        report = None
        files: dict[str, bytes | str] = {}
        if good:
            if progress:
                progress(1.5, "running default checks")
            files["scene.adsl"] = scene.to_bytes()
            digest = content_digest(files["scene.adsl"])
            report = self._default_report(digest, scene_bytes=files["scene.adsl"])
            if report is not None:
                files["report.json"] = json.dumps(report, indent=1)
        files.update(picture_files(pictures or {}))
        layers = list(getattr(result, "layers", []) or [])
        files["run.json"] = json.dumps(
            {
                "stdout": result.stdout or "",
                "seconds": result.seconds,
                "error": error.model_dump() if error else None,
                "layers": layers,
            },
            indent=1,
        )
        rec = self.store.add_version(
            source,
            asset_id=asset_id,
            name=name or (scene.label if good and scene.label else None),
            parent=parent,
            status="ok" if good else "failed",
            files=files,
            error_type=error.type if error else None,
            error_message=error.message if error else None,
            checks_passed=report["passed"] if report else None,
            check_summary=report["summary"] if report else None,
            seconds=float(result.seconds or 0.0),
            parts=len(scene.parts) if good else 0,
            triangles=scene.triangle_count if good else 0,
        )
        if good:
            self.memory.remember((rec.asset_id, rec.version), scene)
            self.memory.remember_digest((rec.asset_id, rec.version), digest)  # the bytes are in hand: no re-read
        return Execution(
            rec,
            error,
            result.stdout or "",
            float(result.seconds or 0.0),
            scene if good else None,
            report,
            layers,
            sandbox_error=result.error,
        )

    # A run's steps, shared by run and arun; ``progress`` hears of them in units
    # of RUN_STEPS (0: sandbox, 1: checks and store, 2: stored / physics).
    def _admit(self, request: RunRequest, progress: Progress | None) -> Any:
        """Check the request before anything runs; the sandbox (its first use starts it)."""
        self.check_source(request.source)
        if request.asset_id is not None:
            self.store.get_asset(request.asset_id)
        if progress:
            progress(0.0, "running the program in the sandbox")
        return self.sandbox

    def pictures_for(self, request: RunRequest) -> dict:
        """The images the run's program may name: the request's, else those the
        version it continues (its parent, or the asset's latest) ran with."""
        if request.pictures is not None:
            return decode_pictures(request.pictures)
        if request.asset_id is None:
            return {}
        rec = self.store.get_version(request.asset_id, request.parent)
        return stored_pictures(self.store.version_dir(rec.asset_id, rec.version))

    def _store(self, request: RunRequest, result: Any, progress: Progress | None, pictures: dict) -> Execution:
        """Check and store the sandbox's result; then the physics checks, when asked for."""
        if progress:
            progress(1.0, "checking and storing")
        ex = self.record_run(
            request.source,
            result,
            asset_id=request.asset_id,
            name=request.name,
            parent=request.parent,
            progress=progress,
            pictures=pictures,
        )
        if progress:
            progress(2.0, "stored")
        if request.physics and ex.ok:
            if progress:
                progress(2.0, "physics checks in MuJoCo")
            moving = any(j.joint_type != "fixed" for j in ex.scene.joints)
            sims = [{"kind": "sim_stands"}] + ([{"kind": "sim_joint", "name": "*"}] if moving else [])
            ex.report = self.check(
                CheckRequest(
                    asset_id=ex.record.asset_id,
                    version=ex.record.version,
                    constraints=sims,
                    defaults=True,
                    session=request.session,
                )
            )
        return ex

    def run(self, request: RunRequest | str, *, progress: Progress | None = None, **fields: Any) -> Execution:
        """Run a program in the sandbox and store it (blocking). ``request`` may be the
        source itself, with the other :class:`RunRequest` fields as keywords."""
        request = _as(RunRequest, request, "source", fields)
        sandbox = self._admit(request, progress)
        pictures = self.pictures_for(request)
        return self._store(request, sandbox.run(request.source, pictures=pictures), progress, pictures)

    async def arun(self, request: RunRequest, *, progress: Progress | None = None) -> Execution:
        """:meth:`run` for an event loop: the same steps, the blocking ones in threads
        (``progress`` is then called from those threads)."""
        import anyio

        request = _as(RunRequest, request, "source", {})
        sandbox = await anyio.to_thread.run_sync(self._admit, request, progress)
        pictures = await anyio.to_thread.run_sync(self.pictures_for, request)
        result = await sandbox.arun(request.source, pictures=pictures)
        return await anyio.to_thread.run_sync(self._store, request, result, progress, pictures)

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
        scene = self.memory.scene(key)
        if scene is not None:
            return scene
        with self._lock(f"scene:{key}"):
            scene = self.memory.scene(key)
            if scene is None:
                from adsl.scene import Scene

                scene = Scene.load(self.store.artifact_path(*key, "scene.adsl"))
                self.memory.remember(key, scene)
            return scene

    def _scene_file(self, rec: VersionRecord) -> dict:
        """How a worker finds a stored version's scene: its digest and file."""
        return dict(
            digest=self._scene_digest(rec.asset_id, rec.version),
            scene_path=self.store.artifact_path(rec.asset_id, rec.version, "scene.adsl"),
        )

    def _default_report(self, digest: str, *, scene_bytes: bytes = b"", scene_path: Path | None = None) -> dict | None:
        """The default checks' report, from a worker; a stopped worker yields a failed report saying why."""
        from adsl_mcp.postpool import PostProcessFailed

        try:
            return self.post.call("default_checks", digest=digest, scene_bytes=scene_bytes, scene_path=scene_path)
        except PostProcessFailed as exc:
            return _unfinished_report(str(exc))
        except Exception as exc:  # a checker bug must not lose the program's result, nor pass it unchecked
            log.exception("default checks crashed; storing the version with a failed report")
            return _unfinished_report(
                f"the default checks failed ({type(exc).__name__}), so this version is "
                "unchecked; the server's log has the details"
            )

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
    def render(self, request: RenderRequest | str, version: int | None = None, **options: Any) -> Rendered:
        """Render (or fetch the cached) views of a stored version. ``request`` may be
        the asset id, with ``version`` and the other :class:`RenderRequest` fields as keywords."""
        request = _as(RenderRequest, request, "asset_id", dict(options, version=version))
        rec = self.ok_version(request.asset_id, request.version)
        scene = self.scene(rec.asset_id, rec.version)
        joint_values = scene.resolve_joint_values(request.joint_values or {})
        highlight = list(request.highlight or [])
        views, elevation, size, mode = request.views, float(request.elevation), request.size, request.mode
        frame, composite = request.frame, request.composite
        params = dict(
            views=views, elevation=elevation, size=size, mode=mode, joint_values=joint_values, highlight=highlight
        )
        if frame:
            params["frame"] = frame  # only when set: the keys of earlier renders stay valid
        key = "std" if params == dict(STANDARD_RENDER, joint_values={}, highlight=[]) else render_key(**params)
        folder = self.store.artifact_path(rec.asset_id, rec.version, "views" if key == "std" else f"views/{key}")
        meta_path = folder / "meta.json"
        with self._lock(f"render:{rec.asset_id}:{rec.version}:{key}"):
            meta = json.loads(meta_path.read_text()) if meta_path.exists() else None
            content = None if meta else (self._scene_digest(rec.asset_id, rec.version), key)
            if meta is None:
                meta = self._reuse_render(content, folder)
            if meta is None:
                with self.slots.hold(request.session, "views"):
                    meta = self.post.call(
                        "render",
                        **self._scene_file(rec),
                        folder=str(folder),
                        composite=composite,
                        params=dict(
                            views=views,
                            elevation=elevation,
                            size=size,
                            mode=mode,
                            joint_values=joint_values or None,
                            highlight=highlight or None,
                            frame=frame or None,
                        ),
                    )
                atomic_write(meta_path, json.dumps(meta))
            comp = folder / "composite.png"
            if composite and not comp.exists():  # views rendered earlier without one: from our own PNGs
                atomic_write(comp, composite_png(None, folder, meta["count"], meta.get("legend")))
            if content is not None:
                self.memory.remember_render(content, folder)
        legend = {k: tuple(v) for k, v in meta["legend"].items()} if meta.get("legend") else None
        return Rendered(
            [folder / f"{i}.png" for i in range(meta["count"])],
            comp if composite else None,
            meta["azimuths"],
            legend,
            key,
            joint_values,
        )

    def _scene_digest(self, asset_id: str, version: int) -> str:
        """Hash of a version's stored scene content: versions with equal digests render identically."""
        return self.memory.digest((asset_id, version), self.store.artifact_path(asset_id, version, "scene.adsl"))

    def _reuse_render(self, content: tuple[str, str], folder: Path) -> dict | None:
        """Link the finished views of another version with the same scene into ``folder``.

        Agents often re-run a program whose geometry did not change (an edit to a
        print, a comment, a name, or the same source again); its images are the
        same, so the GL render and PNG encoding are skipped. Version files are
        immutable, so hard links are safe; meta.json is written last, as the
        marker that the folder is complete.
        """
        donor = self.memory.rendered(content)
        if donor is None or donor == folder:
            return None
        return link_render(donor, folder)

    # -- checks --------------------------------------------------------------
    def check(
        self,
        request: CheckRequest | str,
        constraints: Sequence[Any] | None = None,
        version: int | None = None,
        defaults: bool = False,
    ) -> dict:
        """Verify constraints on a stored version in a worker. ``request`` may be the asset id,
        with the constraints (JSON objects or the checks' pydantic models) and the rest after it."""
        if not isinstance(request, CheckRequest):
            try:  # the CLI and the agents may pass pydantic constraint objects
                constraints = json.loads(json.dumps(list(constraints or []), default=_plain))
            except (TypeError, ValueError) as exc:
                raise UserError(f"constraints are invalid: {exc}. Pass a list of constraint objects (JSON).") from exc
            request = CheckRequest.of(asset_id=request, version=version, constraints=constraints, defaults=defaults)
        rec = self.ok_version(request.asset_id, request.version)
        try:
            constraints = json.loads(json.dumps(request.constraints))
        except (TypeError, ValueError) as exc:
            raise UserError(f"constraints are invalid: {exc}. Pass a list of constraint objects (JSON).") from exc
        with self.slots.hold(request.session, "checks"):
            return self.post.call("check", **self._scene_file(rec), constraints=constraints, defaults=request.defaults)

    # -- exports -------------------------------------------------------------
    def export(
        self, request: ExportRequest | str, fmt: str | None = None, version: int | None = None, collision: str = "auto"
    ) -> Exported:
        """A stored version's export, written once by a worker. ``request`` may be the asset
        id, with the format, version and collision mode (urdf/mjcf: ``auto`` exact primitives
        else convex pieces, ``convex``, or ``mesh``: one hull-colliding mesh per link) after it."""
        if not isinstance(request, ExportRequest):
            fmt = fmt.lower().lstrip(".") if isinstance(fmt, str) else fmt
            request = ExportRequest.of(asset_id=request, format=fmt, version=version, collision=collision)
        fmt, collision = request.format, request.collision
        rec = self.ok_version(request.asset_id, request.version)
        exports = self.store.artifact_path(rec.asset_id, rec.version, "exports")
        lock = f"export:{rec.asset_id}:{rec.version}:{fmt}:{collision}"
        with self._lock(lock):
            if fmt in BUNDLE_FORMATS:
                main = BUNDLE_FORMATS[fmt]
                root = exports / (fmt if collision == "auto" else f"{fmt}-{collision}")
                if not (root / main).exists():
                    self._export(rec, fmt, root, request.session, main=main, collision=collision)
                files = sorted(p for p in root.rglob("*") if p.is_file())
                # the main file first, then its sidecar JSON beside it, then the meshes
                files.sort(key=lambda p: (p.name != main, p.parent != root))
                return Exported(fmt, files, root)
            target = exports / f"scene.{fmt}"
            if not target.exists():
                self._export(rec, fmt, target, request.session)
            # OBJ colours live in a material library written beside it.
            companions = [target.with_suffix(".mtl")] if fmt == "obj" else []
            return Exported(fmt, [target, *(p for p in companions if p.exists())], exports)

    def _export(self, rec: VersionRecord, fmt: str, target: Path, session: str | None, **options: str) -> None:
        """Write the export in a worker, atomically (a file, or a bundle directory)."""
        with self.slots.hold(session, "export"):
            self.post.call("export", **self._scene_file(rec), format=fmt, target=str(target), options=options)


def _as(kind: type, request: Any, first: str, fields: dict[str, Any]) -> Any:
    """``request`` itself when it is a ``kind``, else the ``kind`` whose field ``first`` it is."""
    if isinstance(request, kind):
        if any(v is not None for v in fields.values()):
            raise TypeError(f"pass either a {kind.__name__} or its fields, not both")
        return request
    return kind.of(**{first: request}, **{k: v for k, v in fields.items() if v is not None})


def _plain(value: Any) -> Any:
    """JSON form of a constraint model (the CLI and agents may pass pydantic objects)."""
    if hasattr(value, "model_dump"):
        return value.model_dump(mode="json", exclude_none=True)
    raise TypeError(f"{type(value).__name__} is not a constraint object")


def _unfinished_report(why: str) -> dict:
    """A failed report for default checks that were stopped: nothing unchecked passes."""
    from adsl.checks.schema import Report, Verdict

    return Report.from_verdicts(
        [
            Verdict(
                id="default:unfinished",
                kind="budget",
                passed=False,
                severity="error",
                message=why,
                hint="The program ran; only its checks were stopped. Simplify the scene and run it again.",
            )
        ]
    ).model_dump(mode="json")
