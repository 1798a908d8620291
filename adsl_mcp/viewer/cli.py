"""``adsl view ASSET_OR_FILE``: open the interactive viewer in a browser.

ASSET_OR_FILE is an aDSL program (``.py``, run in the sandbox), a saved scene
(``.adsl``), a binary glTF (``.glb``; aDSL's exports keep their joints), the
id of an asset in the store (all its versions can then be picked in the
page), or the name of a bundled example (``adsl examples``).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

from .sources import GlbSource, SceneSource, StaticSource, StoreSource, ViewerError

__all__ = ["main", "resolve_target"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="adsl view",
        description="Serve an interactive 3D viewer (orbit, part tree, joint sliders) on 127.0.0.1.",
    )
    p.add_argument(
        "target",
        metavar="ASSET_OR_FILE",
        help="a program .py, a scene .adsl, a .glb, a stored asset id, or an example name",
    )
    p.add_argument("--port", type=int, default=0, help="port to listen on (default: a free one)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: 127.0.0.1, local only)")
    p.add_argument("--no-browser", action="store_true", help="only print the URL")
    p.add_argument("--workspace", type=Path, default=None, help="store directory for asset ids")
    p.add_argument(
        "--unsafe-no-sandbox", action="store_true", help="run a .py program without isolation (trusted code only)"
    )
    return p


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9_-]+", "-", name.lower()).strip("-")[:64] or "scene"


def _run_program(path: Path, unsafe: bool = False) -> StoreSource:
    """Run an untrusted program through an ``App`` over a scratch store (removed at exit):
    in the sandbox, never in this process, and its GLB made by a worker."""
    import atexit
    import shutil
    import tempfile

    from adsl_mcp.app import App
    from adsl_mcp.config import ServerConfig
    from adsl_mcp.errors import UserError
    from adsl_mcp.requests import RunRequest

    scratch = Path(tempfile.mkdtemp(prefix="adsl-view-"))
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)
    app = App(ServerConfig(workspace=scratch, workers=1, unsafe_no_sandbox=unsafe))
    try:
        ex = app.run(RunRequest.of(source=path.read_text("utf-8"), name=_slug(path.stem)))
    except UserError as exc:
        app.close()
        raise ViewerError(f"cannot run {path}: {exc}") from None
    if not ex.ok:
        app.close()
        err = ex.error
        where = f" (line {err.line})" if err.line else ""
        hint = f"\nhint: {err.hint}" if err.hint else ""
        raise ViewerError(f"{path} failed: {err.type}: {err.message}{where}{hint}")
    return StoreSource(app, ex.record.asset_id)


def resolve_target(target: str, workspace: Path | None = None, *, unsafe: bool = False) -> SceneSource:
    """Turn ASSET_OR_FILE into a scene source, with an error saying what was tried."""
    path = Path(target)
    if path.is_file():
        if path.suffix == ".py":
            return _run_program(path, unsafe)
        if path.suffix == ".adsl":
            from adsl.scene import Scene

            try:
                return StaticSource(Scene.load(path), _slug(path.stem))
            except ValueError as exc:
                raise ViewerError(f"{path} is not a readable scene file: {exc}") from None
        if path.suffix == ".glb":
            return GlbSource(path, _slug(path.stem))
        raise ViewerError(
            f"{path}: expected an aDSL program (.py), a saved scene (.adsl) or a binary glTF (.glb), "
            f"got {path.suffix or 'no suffix'!r}"
        )
    if path.suffix in (".adsl", ".glb") or os.sep in target:
        raise ViewerError(f"no such file: {target}")
    from adsl_mcp import docs
    from adsl_mcp.store import Store, default_workspace

    root = Path(workspace or default_workspace())
    tried = f"there is no asset store at {root}"
    if (root / "index.sqlite").exists():
        try:
            from adsl_mcp.app import App
            from adsl_mcp.config import ServerConfig

            return StoreSource(App(ServerConfig(workspace=root), Store(root)), target)
        except ViewerError as exc:
            tried = f"the store at {root} says: {exc}"
    example = target.removesuffix(".py")
    if example in docs.example_names():
        return _run_program(docs.examples_dir() / f"{example}.py", unsafe)
    raise ViewerError(
        f"{target!r} is not a file, a stored asset or a bundled example ({tried}). "
        f"Pass a .py/.adsl/.glb file, --workspace DIR for another store, or an example: "
        f"{', '.join(docs.example_names())}"
    )


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    source = None
    try:
        source = resolve_target(args.target, args.workspace, unsafe=args.unsafe_no_sandbox)
        if isinstance(source, StoreSource):
            from .server import store_lookup

            lookup = store_lookup(source.app)
        else:
            from .server import single_scene_lookup

            lookup = single_scene_lookup(source)
        if not source.is_glb:
            source.manifest()  # fail now, not in the browser
        has_screen = sys.platform in ("darwin", "win32") or bool(
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        )
        from .server import LOOPBACK, serve

        def ready(url: str) -> None:
            if args.host not in LOOPBACK:
                print(f"warning: serving on {args.host}: anyone who can reach it sees the asset", file=sys.stderr)
            print(f"aDSL viewer for {source.asset_id}: {url}", flush=True)
            print("press Ctrl+C to stop", file=sys.stderr, flush=True)

        serve(
            lookup,
            source.asset_id,
            host=args.host,
            port=args.port,
            open_browser=not args.no_browser and has_screen,
            on_ready=ready,
        )
    except ViewerError as exc:
        print(f"adsl view: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        pass
    finally:
        if isinstance(source, StoreSource):
            source.app.close()  # its post-processing workers
    return 0


if __name__ == "__main__":
    sys.exit(main())
