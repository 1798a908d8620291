"""Inside a post-processing worker: checks, renders and exports of one scene.

A program's scene is untrusted data, and the native code that checks,
renders and exports it (coal, manifold3d, Mesa) can crash, hang or balloon on
input nobody foresaw. So that work runs here, in a separate process that the
server's :mod:`adsl_mcp.postpool` starts, bounds (address-space limit set at
start-up, wall-clock budget per call) and replaces when it dies; the server
process, with the MCP sessions and the store, never runs it.

Wire format (both directions, over the worker's stdin/stdout): a frame is a
4-byte little-endian JSON length, the JSON, an 8-byte payload length and the
payload (scene bytes, or nothing). No pickle crosses.

Requests: ``{"op", "digest", "scene_path"?, ...params}`` with the scene as
the payload when it has no file yet. Replies: ``{"ok": true, "value": ...}``
or ``{"ok": false, "kind": "user" | "memory" | "internal" | "missing", "message"}``.
Decoded scenes are kept per worker in an LRU bounded by bytes; a request that
names a scene by digest alone which the worker has since dropped gets
``missing``, and the pool sends the scene again.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import struct
import sys
import tempfile
import traceback
from collections import OrderedDict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

_JSON_LEN = struct.Struct("<I")
_PAYLOAD_LEN = struct.Struct("<Q")
MAX_REQUEST_JSON = 16 << 20
# zlib level of the view PNGs: level 6 takes twice as long for a file about a
# third smaller (8 views at 1024²: 0.42 s vs 0.23 s on this project's machine).
PNG_LEVEL = 3
SCENE_CACHE_BYTES = int(os.environ.get("ADSL_MCP_POST_CACHE_MB", "256")) << 20


# -- framing (shared with the server side) -------------------------------------


def write_frame(fd: int, header: dict, payload: bytes = b"") -> None:
    body = json.dumps(header).encode()
    data = memoryview(_JSON_LEN.pack(len(body)) + body + _PAYLOAD_LEN.pack(len(payload)) + payload)
    while data:
        data = data[os.write(fd, data) :]


def _read_exact(fd: int, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = os.read(fd, min(left, 1 << 20))
        if not chunk:
            raise EOFError("the other end closed the pipe")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def read_frame(fd: int, max_json: int = MAX_REQUEST_JSON) -> tuple[dict, bytes]:
    (n,) = _JSON_LEN.unpack(_read_exact(fd, _JSON_LEN.size))
    if n > max_json:
        raise ValueError(f"frame header of {n} bytes is larger than {max_json}")
    header = json.loads(_read_exact(fd, n))
    (m,) = _PAYLOAD_LEN.unpack(_read_exact(fd, _PAYLOAD_LEN.size))
    return header, _read_exact(fd, m) if m else b""


# -- the work ------------------------------------------------------------------


class UserFacing(Exception):
    """A refusal the caller can fix (a bad selector, an empty scene): its text goes back as is."""


class SceneMissing(Exception):
    """The request named a scene by digest alone, and this worker no longer holds it."""


class Worker:
    def __init__(self) -> None:
        self._scenes: OrderedDict[str, tuple[object, int]] = OrderedDict()
        self._bytes = 0

    def scene(self, request: dict, payload: bytes):
        digest = request["digest"]
        hit = self._scenes.get(digest)
        if hit is not None:
            self._scenes.move_to_end(digest)
            return hit[0]
        if not payload and not request.get("scene_path"):
            raise SceneMissing(digest)  # evicted since the pool last sent it: the pool sends it again
        from adsl.scene import Scene

        data = payload or Path(request["scene_path"]).read_bytes()
        scene = Scene.from_bytes(data)
        size = sum(p.vertices.nbytes + p.faces.nbytes for p in scene.parts) + len(data)
        self._scenes[digest] = (scene, size)
        self._bytes += size
        while len(self._scenes) > 1 and self._bytes > SCENE_CACHE_BYTES:
            _, (_, dropped) = self._scenes.popitem(last=False)
            self._bytes -= dropped
        return scene

    def handle(self, request: dict, payload: bytes):
        op = request["op"]
        scene = self.scene(request, payload)
        if op == "default_checks":
            from adsl.checks import default_checks

            return default_checks(scene).model_dump(mode="json")
        if op == "check":
            from adsl.checks import check_constraints
            from adsl.errors import AdslError

            try:
                report = check_constraints(scene, request["constraints"], defaults=request["defaults"])
            except AdslError as exc:  # anything else a checker raises is a bug: an internal error
                raise UserFacing(
                    f"constraints are invalid: {exc}. See the constraint vocabulary in the "
                    "check_constraints description (or adsl://docs/reference)."
                ) from exc
            return report.model_dump(mode="json")
        if op == "render":
            return render(scene, request)
        if op == "export":
            return export(scene, request["format"], Path(request["target"]), **request.get("options", {}))
        raise ValueError(f"unknown operation {op!r}")


def render(scene, request: dict) -> dict:
    """Render the views into ``request["folder"]`` (and the composite when asked); returns meta."""
    from adsl.errors import AdslError
    from adsl.render import render_views, to_png
    from adsl_mcp.store import atomic_write

    folder = Path(request["folder"])
    params = request["params"]
    try:
        out = render_views(scene, **params)
    except AdslError as exc:  # bad selector, mode clash, empty scene; no EGL here
        raise UserFacing(str(exc)) from exc
    legend = getattr(out, "legend", None)
    meta = {"azimuths": [float(a) for a in out.azimuths], "count": len(out.images),
            "legend": {k: [int(c) for c in rgb] for k, rgb in legend.items()} if legend else None}  # fmt: skip
    jobs = [(folder / f"{i}.png", lambda image=image: to_png(image, compress_level=PNG_LEVEL))
            for i, image in enumerate(out.images)]  # fmt: skip
    if request.get("composite"):
        from adsl_mcp.composite import composite_png

        jobs.insert(0, (folder / "composite.png", lambda: composite_png(out, folder, meta["count"])))
    # zlib lets go of the GIL: the PNGs encode on every core at once.
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for path, data in zip([p for p, _ in jobs], pool.map(lambda job: job[1](), jobs), strict=True):
            atomic_write(path, data)
    return meta


def export(scene, fmt: str, target: Path, main: str | None = None, collision: str = "auto") -> None:
    """Write ``scene`` as ``fmt`` at ``target`` atomically: a file, or for a
    bundle format (URDF, MJCF, USD) a directory holding ``main``, meshes and sidecar."""
    from adsl.errors import AdslError
    from adsl.export import export_glb, export_mesh

    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        if main is None:
            # The exporters write atomically themselves (temp file + rename), and
            # an OBJ must keep its own name so its .mtl reference stays valid.
            (export_glb if fmt == "glb" else export_mesh)(scene, target)
            return
        from adsl.export import export_mjcf, export_urdf, export_usd

        if fmt == "usd":
            _imports_settled()
        tmp = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}-"))
        try:
            writer = {".urdf": export_urdf, ".xml": export_mjcf, ".usdc": export_usd}[Path(main).suffix]
            writer(scene, tmp / main, collision=collision)
            if target.exists():  # a half-made directory from a killed process
                shutil.rmtree(target)
            os.replace(tmp, target)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    except AdslError as exc:  # an asset the exporter cannot write (e.g. no geometry): the caller's to fix
        raise UserFacing(f"export {fmt}: {exc}") from exc


WARM_KINDS = ("checks", "gl")  # what a worker loads before its first call


def _preload(kinds: tuple[str, ...]) -> None:
    """Load before the first call what the worker is for, so a call's budget
    measures its work, not one-time imports.

    ``checks``: the checkers and exporters (coal and manifold3d), before the
    worker says it is ready. ``gl``: pyrender, the GL context and the
    shaders, in the background (a first render waits for it there; a worker
    that never renders does not); with ``gl`` alone (a worker started to
    render beside one for the checks) only the shaded mode's shaders."""
    import threading

    def warm_gl() -> None:
        try:
            if "checks" not in kinds:  # a render-only worker (postpool sends it nothing else)
                from adsl.render._gl import declare_render_only

                declare_render_only()
            from adsl.render import warm_up

            warm_up(size=256, modes=("shaded",) if "checks" not in kinds else None)
        except Exception:  # no EGL here: the first render says so
            pass

    if "checks" in kinds:
        import adsl.checks  # coal and manifold3d load on first use, below
        import adsl.export  # noqa: F401
        from adsl.checks.geometry import Geometry  # noqa: F401
        from adsl.meshes import manifold_from_mesh  # noqa: F401

        try:
            import coal  # noqa: F401
        except ImportError:
            pass
    if "gl" in kinds:
        global _GL_WARM_UP
        _GL_WARM_UP = threading.Thread(target=warm_gl, name="adsl-gl-warm-up", daemon=True)
        _GL_WARM_UP.start()


_GL_WARM_UP = None  # the background GL warm-up thread, while it may still be importing


def _imports_settled() -> None:
    """Wait for the GL warm-up's imports to finish. usd-core's extension modules take the
    GIL inside their dlopen initialisers, so importing pxr while another thread loads an
    extension module deadlocks both (seen: a 6-part box's USD export stalled 60 s)."""
    if _GL_WARM_UP is not None:
        _GL_WARM_UP.join()


OUT_OF_MEMORY_STATUS = 3  # the exit status that says so, should even the reply fail
_OOM_BODY = json.dumps({"ok": False, "kind": "memory", "message": "ran out of memory"}).encode()
_OOM_FRAME = _JSON_LEN.pack(len(_OOM_BODY)) + _OOM_BODY + _PAYLOAD_LEN.pack(0)  # built now: no allocation later


def _out_of_memory(reply_fd: int) -> None:
    """State after a failed allocation is not to be trusted: answer, then leave to be replaced."""
    try:
        os.write(reply_fd, _OOM_FRAME)
    finally:
        os._exit(OUT_OF_MEMORY_STATUS)


def main() -> None:
    """Serve requests on stdin/stdout until stdin closes."""
    memory = int(sys.argv[1]) if len(sys.argv) > 1 else 0
    kinds = tuple(k for k in (sys.argv[2] if len(sys.argv) > 2 else ",".join(WARM_KINDS)).split(",")
                  if k in WARM_KINDS)  # fmt: skip
    if memory:
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    # Frames go out on a private copy of stdout; anything a library prints lands on stderr.
    reply_fd, request_fd = os.dup(1), 0
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    worker = Worker()
    _preload(kinds)
    try:
        _serve(worker, kinds, request_fd, reply_fd)
    except BrokenPipeError:  # the pool is gone (a CLI that stopped at a usage error): nobody to tell
        os._exit(0)


def _serve(worker: Worker, kinds: tuple[str, ...], request_fd: int, reply_fd: int) -> None:
    write_frame(reply_fd, {"ok": True, "value": "ready", "pid": os.getpid(), "warm": list(kinds)})
    while True:
        try:
            request, payload = read_frame(request_fd)
        except EOFError:
            os._exit(0)
        except MemoryError:
            _out_of_memory(reply_fd)
        try:
            value = worker.handle(request, payload)
            reply = {"ok": True, "value": value}
        except UserFacing as exc:
            reply = {"ok": False, "kind": "user", "message": str(exc)}
        except SceneMissing:
            reply = {"ok": False, "kind": "missing", "message": "scene not held"}
        except MemoryError:
            _out_of_memory(reply_fd)
        except Exception as exc:
            traceback.print_exc()
            reply = {"ok": False, "kind": "internal", "message": f"{type(exc).__name__}: {exc}"}
        write_frame(reply_fd, reply)


if __name__ == "__main__":
    main()
