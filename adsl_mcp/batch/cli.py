"""``adsl batch INPUT --out DATASET``: the command line of the batch runner.

Exit status: 0 every item finished without failing, 1 some item failed,
2 bad usage, 130 interrupted (the dataset is resumable with ``--resume``).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from adsl.choices import COLLISION_MODES, EXPORT_FORMATS
from adsl_mcp.config import add_limit_arguments, limits_from_args

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return value


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text!r}")
    return value


def parser() -> argparse.ArgumentParser:
    from adsl_mcp.batch.engines import ENGINES, default_workers

    p = argparse.ArgumentParser(
        prog="adsl batch",
        description="Run many prompts through the agent loop (--mode create) or many programs through "
        "run/render/check/export (--mode run) into one dataset folder.",
    )
    p.add_argument(
        "input",
        type=Path,
        help="JSONL of prompts ({id, request, image?, articulated?}) for create; "
        "a folder of .py programs or JSONL of {id, source|path} for run",
    )
    p.add_argument("--out", required=True, type=Path, help="the dataset folder (created if missing)")
    p.add_argument("--mode", choices=["create", "run"], default="run", help="default run")
    p.add_argument(
        "--engine",
        choices=ENGINES,
        default="local",
        help="local: a process pool on this machine (default); ray: Ray tasks",
    )
    p.add_argument("--address", help="Ray cluster address for --engine ray (default: a local Ray instance)")
    p.add_argument(
        "--workers",
        type=_positive,
        default=default_workers(),
        help=f"items done at once (default: the cores, {default_workers()})",
    )
    p.add_argument(
        "--concurrency",
        type=_positive,
        default=4,
        help="model calls in flight at once across the whole batch (default 4)",
    )
    p.add_argument("--rpm", type=_positive, default=None, help="model calls started per minute (default: no limit)")
    p.add_argument(
        "--retries",
        type=int,
        default=4,
        help="retries of a model call on rate limits and server errors, with exponential backoff (default 4)",
    )
    p.add_argument("--price-in", type=_non_negative, help="US dollars per million input tokens, for the cost column")
    p.add_argument("--price-out", type=_non_negative, help="US dollars per million output tokens")
    p.add_argument(
        "--export", default="glb", metavar="FORMATS", help="comma-separated export formats for each item (default glb)"
    )
    p.add_argument(
        "--collision",
        default="auto",
        choices=COLLISION_MODES,
        help="URDF/MJCF collision shapes (as in `adsl run`; default auto)",
    )
    p.add_argument("--render", action="store_true", help="write each item's 8-view composite views.png")
    p.add_argument("--size", type=_positive, default=256, help="pixels per view with --render (default 256)")
    p.add_argument("--max-rounds", type=_positive, default=4, help="agent rounds per prompt (create; default 4)")
    p.add_argument(
        "--outside-paths",
        action="store_true",
        help="let input lines name programs and images outside the input file's folder",
    )
    p.add_argument("--resume", action="store_true", help="keep finished items, redo partial ones, do the rest")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress display; only the final summary")
    add_limit_arguments(p)
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        args = parser().parse_args(argv)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    from adsl_mcp.batch.engines import LocalEngine, RayEngine
    from adsl_mcp.batch.items import BatchInputError, load_items
    from adsl_mcp.batch.run import DatasetInUse, Progress, run_batch
    from adsl_mcp.batch.work import Job
    from adsl_mcp.pipeline import export_formats

    formats, bad = export_formats(args.export)
    if bad:
        return _usage(f"--export {','.join(bad)} is not supported; choose from {','.join(EXPORT_FORMATS)}")
    if args.address and args.engine != "ray":
        return _usage("--address is the Ray cluster's address: it needs --engine ray")
    try:
        items = load_items(args.input, args.mode, outside_paths=args.outside_paths)
    except BatchInputError as exc:
        return _usage(str(exc))
    llm_env = {k: v for k, v in os.environ.items() if k.startswith(("ADSL_LLM_", "OPENAI_", "ANTHROPIC_"))}
    if args.mode == "create":
        from adsl_mcp.agents.backends import NotConfigured, backend_from_env

        try:  # fail before the first item, not in every one of them
            backend_from_env(env=llm_env)
        except NotConfigured as exc:
            return _usage(f"--mode create needs a model endpoint: {exc}")
    job = Job(
        mode=args.mode,
        out=str(args.out.resolve()),
        render=args.render,
        size=args.size,
        formats=tuple(formats),
        collision=args.collision,
        max_rounds=args.max_rounds,
        limits={k: v for k, v in limits_from_args(args).items() if v is not None},
        llm_env=llm_env,
        price_in=args.price_in,
        price_out=args.price_out,
        retries=args.retries,
    )
    limits = {"concurrency": args.concurrency, "rpm": args.rpm or 0}
    engine = (
        RayEngine(args.workers, address=args.address, **limits)
        if args.engine == "ray"
        else LocalEngine(args.workers, **limits)
    )
    from adsl_mcp.batch.work import read_record

    skipped = sum(read_record(job.out, i.id) is not None for i in items) if args.resume else 0
    progress = Progress(len(items), skipped, quiet=args.quiet)
    try:
        result = run_batch(job, items, engine, resume=args.resume, progress=progress)
    except DatasetInUse as exc:
        return _usage(str(exc))
    except RuntimeError as exc:  # the engine cannot start (Ray missing, cluster unreachable)
        print(f"adsl batch: {exc}", file=sys.stderr)
        return EXIT_USAGE
    s = result.summary
    kept = f", {result.skipped} kept from before" if result.skipped else ""
    print(
        f"{s['finished']}/{s['items']} items: {s['ok']} ok, {s['unapproved']} unapproved, {s['failed']} failed"
        f"{kept}; execution success {_pct(s['execution_success_rate'])}"
        + (
            f", approval {_pct(s.get('approval_rate'))}, mean rounds {s.get('mean_rounds')}, "
            f"tokens {s.get('tokens_in', 0)} in / {s.get('tokens_out', 0)} out"
            if args.mode == "create"
            else ""
        )
    )
    for kind, ids in s["failures_by_type"].items():
        print(f"  {kind}: {len(ids)} ({', '.join(ids[:8])}{', ...' if len(ids) > 8 else ''})")
    print(f"wrote {args.out}/: index.jsonl, summary.json, report.html, items/")
    if result.interrupted:
        print(
            f"interrupted: run the same command with --resume to finish the remaining "
            f"{s['items'] - s['finished']} item(s)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    return EXIT_FAILED if s["failed"] else EXIT_OK


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f}%"


def _usage(message: str) -> int:
    print(f"adsl batch: {message}", file=sys.stderr)
    return EXIT_USAGE
