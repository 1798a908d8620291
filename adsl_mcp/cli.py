"""The ``adsl`` command line: run programs, batch them, list examples, open the viewer.

``adsl run FILE --out DIR [--render] [--export glb,urdf] [--check c.json]``
runs a program through the same sandbox as the MCP server and writes::

    DIR/program.py   DIR/scene.adsl   DIR/report.json
    DIR/views/view_0.png .. view_7.png   DIR/views.png   (--render)
    DIR/scene.glb  DIR/scene.obj  DIR/urdf/robot.urdf + meshes  DIR/mjcf/robot.xml + meshes
    DIR/usd/robot.usdc (binary USD)   (--export)

Exit status: 0 success, 1 the program failed, 2 bad usage, 3 a check
failed (an error-severity default check, or a --check constraint).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from adsl.choices import COLLISION_MODES, EXPORT_FORMATS, VIEW_COUNT, VIEW_SIZE
from adsl_mcp import docs
from adsl_mcp.config import add_limit_arguments

__all__ = ["main"]

EXIT_OK, EXIT_PROGRAM, EXIT_USAGE, EXIT_CHECKS = 0, 1, 2, 3


class Progress:
    """Step lines on stderr; redrawn in place with timings on a terminal."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.tty = enabled and sys.stderr.isatty()
        self.start = time.perf_counter()
        self.step_start = self.start
        self.label = ""

    def step(self, label: str) -> None:
        self.done()
        self.label, self.step_start = label, time.perf_counter()
        if self.tty:
            print(f"  .. {label}", end="\r", file=sys.stderr, flush=True)

    def done(self, status: str = "ok") -> None:
        if self.label and self.enabled:
            elapsed = time.perf_counter() - self.step_start
            print(
                f"  {status:>4} {self.label} ({elapsed:.2f} s)" + (" " * 10 if self.tty else ""),
                file=sys.stderr,
                flush=True,
            )
        self.label = ""


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="adsl", description="aDSL: run, render, check and export 3D-asset programs.")
    sub = p.add_subparsers(dest="command", required=True, metavar="{run,batch,examples,view}")

    run = sub.add_parser(
        "run",
        help="run a program and write its scene, views, exports and report",
        description="Run an aDSL program in the sandbox and write the results to --out.",
    )
    run.add_argument("file", help="program file, or the name of a bundled example (see `adsl examples`)")
    run.add_argument("--out", required=True, type=Path, help="output directory (created if missing)")
    run.add_argument("--render", action="store_true", help=f"write {VIEW_COUNT} views and a composite image")
    run.add_argument("--size", type=int, default=VIEW_SIZE, help=f"pixel size of each view (default {VIEW_SIZE})")
    run.add_argument(
        "--mode", default="shaded", choices=["shaded", "parts", "depth"], help="render mode (default shaded)"
    )
    run.add_argument(
        "--export", default="", metavar="FORMATS", help="comma-separated export formats: glb,urdf,mjcf,usd,obj,stl,ply"
    )
    run.add_argument(
        "--collision",
        default="auto",
        choices=COLLISION_MODES,
        help="URDF/MJCF collision shapes: auto (exact primitives, else convex pieces; default), "
        "convex (convex meshes only) or mesh (one mesh per link, as simulators' hulls)",
    )
    run.add_argument(
        "--check",
        type=Path,
        metavar="CONSTRAINTS.json",
        help="JSON list of constraints to verify (added to report.json)",
    )
    run.add_argument(
        "--picture",
        action="append",
        default=[],
        metavar="NAME=FILE",
        help="an image (PNG, JPEG or WebP, <= 1024 px a side) the program reads as picture('NAME'); repeatable",
    )
    run.add_argument("--workspace", type=Path, help="also keep the run in this asset store")
    add_limit_arguments(run)
    run.add_argument("--unsafe-no-sandbox", action="store_true", help="run without isolation (trusted code only)")
    run.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")

    ex = sub.add_parser("examples", help="list the bundled example programs (or print one)")
    ex.add_argument("name", nargs="?", help="print this example's program")

    sub.add_parser("batch", help="many prompts or programs into one dataset (see `adsl batch --help`)", add_help=False)
    sub.add_parser("view", help="open the interactive 3D viewer (see `adsl view --help`)", add_help=False)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["view"]:
        return _view(argv[1:])
    if argv[:1] == ["batch"]:
        from adsl_mcp.batch.cli import main as batch_main

        return batch_main(argv[1:])
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2), already printed
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if args.command == "examples":
        return _examples(args.name)
    return _run(args)


def _view(argv: list[str]) -> int:
    try:
        from adsl_mcp.viewer.cli import main as view_main
    except ImportError as exc:
        print(f"adsl view: the viewer is not available in this build ({exc})", file=sys.stderr)
        return EXIT_USAGE
    return int(view_main(argv) or 0)


def _examples(name: str | None) -> int:
    if name:
        try:
            sys.stdout.write(docs.example_source(name))
        except KeyError as exc:
            print(f"adsl examples: {exc.args[0]}", file=sys.stderr)
            return EXIT_USAGE
        return EXIT_OK
    for stem in docs.example_names():
        path = docs.examples_dir() / f"{stem}.py"
        first = path.read_text("utf-8").lstrip().splitlines()[0].strip('"# ') if path.stat().st_size else ""
        print(f"{stem:<22} {first}")
    print("\nrun one: adsl run NAME --out out --render   (files: " + str(docs.examples_dir()) + ")", file=sys.stderr)
    return EXIT_OK


def resolve_program(spec: str) -> Path:
    """A path, the same path plus ``.py``, or a bundled example's name
    (``examples/laptop`` finds the bundled laptop from any directory)."""
    path = Path(spec)
    for candidate in (path, path.with_name(path.name + ".py")):
        if candidate.is_file():
            return candidate
    stem = path.name.removesuffix(".py")
    if stem in docs.example_names() and (len(path.parts) == 1 or path.parent.name == "examples"):
        return docs.examples_dir() / f"{stem}.py"
    names = ", ".join(docs.example_names())
    raise FileNotFoundError(f"no program file {spec!r} (and no example of that name; examples: {names})")


def _picture_args(specs: list[str]) -> dict[str, str] | None:
    """``--picture NAME=FILE`` options as the run request's base64 pictures."""
    import base64

    from adsl_mcp.app import UserError

    out = {}
    for spec in specs:
        name, sep, file = spec.partition("=")
        if not sep or not name or not file:
            raise UserError(f"--picture {spec!r} must be NAME=FILE, e.g. --picture painting=photo.png")
        out[name] = base64.b64encode(Path(file).read_bytes()).decode("ascii")
    return out or None


def _run(args: argparse.Namespace) -> int:
    # The post-processing workers start first, beside everything below: one
    # loads the checkers and exporters, one (for --render) brings up GL.
    from adsl_mcp.postpool import PostPool, pool_size

    post = PostPool(pool_size())
    post.start_workers(("checks",), *([("gl",)] if args.render else []))
    try:
        return _run_with(args, post)
    finally:
        post.close()


def _run_with(args: argparse.Namespace, post) -> int:
    from adsl_mcp.app import App, UserError
    from adsl_mcp.config import ServerConfig, limits_from_args
    from adsl_mcp.pipeline import export_formats, write_version
    from adsl_mcp.requests import CheckRequest, RunRequest

    formats, bad = export_formats(args.export)
    if bad:
        print(
            f"adsl run: --export {','.join(bad)} is not supported; choose from {','.join(EXPORT_FORMATS)}",
            file=sys.stderr,
        )
        return EXIT_USAGE
    try:
        program = resolve_program(args.file)
        constraints = json.loads(args.check.read_text("utf-8")) if args.check else None
    except (OSError, json.JSONDecodeError) as exc:
        print(f"adsl run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    if constraints is not None and not isinstance(constraints, list):
        print(f"adsl run: {args.check} must hold a JSON list of constraints", file=sys.stderr)
        return EXIT_USAGE

    from adsl_mcp.app import limits_problem

    progress = Progress(not args.quiet)
    config = ServerConfig(
        workspace=args.workspace, workers=1, unsafe_no_sandbox=args.unsafe_no_sandbox, **limits_from_args(args)
    )
    problem = limits_problem(config)  # the flags are checked already; this finds bad ADSL_MCP_* variables
    if problem:
        print(f"adsl run: invalid sandbox limit ({problem})", file=sys.stderr)
        return EXIT_USAGE
    scratch = None if args.workspace else tempfile.mkdtemp(prefix="adsl-run-")
    if scratch:
        from dataclasses import replace

        config = replace(config, workspace=Path(scratch))
    app = App(config, post=post)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    try:
        source = program.read_text("utf-8")
        pictures = _picture_args(args.picture)
        progress.step(f"running {program.name} in the sandbox")
        ex = app.run(RunRequest.of(source=source, name=program.stem, pictures=pictures))
        shutil.copyfile(
            app.store.artifact_path(ex.record.asset_id, ex.record.version, "program.py"), out / "program.py"
        )
        if not ex.ok:
            progress.done("FAIL")
            from adsl_mcp.summaries import error_text

            print(error_text(ex.error), file=sys.stderr)
            if ex.stdout.strip():
                print(f"stdout:\n{ex.stdout}", file=sys.stderr)
            return EXIT_PROGRAM
        rid, ver = ex.record.asset_id, ex.record.version
        report = ex.report or {"passed": False, "verdicts": [], "summary": "default checks unavailable (see the log)"}
        if constraints is not None:
            progress.step(f"checking {len(constraints)} constraint(s)")
            report = app.check(CheckRequest.of(asset_id=rid, version=ver, constraints=constraints, defaults=True))
        write_version(
            app,
            rid,
            ver,
            out,
            report=report,
            render=args.render,
            size=args.size,
            mode=args.mode,
            formats=formats,
            collision=args.collision,
            step=progress.step,
        )
        progress.done()
        return _summary(ex, report, out, constraints is not None, args.workspace)
    except (UserError, FileNotFoundError) as exc:
        progress.done("FAIL")
        print(f"adsl run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        app.close()
        if scratch:
            shutil.rmtree(scratch, ignore_errors=True)


def _summary(ex, report: dict, out: Path, checked: bool, workspace: Path | None) -> int:
    from adsl_mcp.models import Verdict
    from adsl_mcp.summaries import verdict_lines

    scene = ex.scene
    b = scene.bounds
    size = b[1] - b[0]
    print(
        f"{len(scene.parts)} parts, {scene.triangle_count} triangles, {len(scene.joints)} joints, "
        f"size {size[0]:.3f} x {size[1]:.3f} x {size[2]:.3f} m, ran in {ex.seconds:.2f} s"
    )
    verdicts = [Verdict(**v) for v in report.get("verdicts", [])]
    failed = [v for v in verdicts if not v.passed]
    print(f"checks: {'PASSED' if report.get('passed') else 'FAILED'}: {report.get('summary', '')}")
    for line in verdict_lines(failed, limit=20):
        print(line)
    if workspace:
        print(f"stored as {ex.record.asset_id} v{ex.record.version} in {workspace}")
    print(f"wrote {out}/: " + ", ".join(sorted(p.name for p in out.iterdir())))
    return EXIT_OK if report.get("passed", True) else EXIT_CHECKS


def console() -> None:
    """The ``adsl`` command. After ``adsl run`` it leaves at once: every file
    is written and closed and the workers are stopped, so the interpreter's
    teardown (0.05-0.1 s of module clean-up) would add nothing but time."""
    argv = sys.argv[1:]
    from adsl_mcp.terminal import InertStream

    sys.stdout, sys.stderr = InertStream(sys.stdout), InertStream(sys.stderr)  # a run's text cannot steer the terminal
    try:
        code = main(argv)
        sys.stdout.flush()
    except BrokenPipeError:  # stdout closed early (`adsl run ... | head -1`): nobody left to tell
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so the exit's own flush is quiet
        code = 1
    if argv[:1] == ["run"]:
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    console()
