"""Simulation benchmark: collision geometry per example, MJCF export, physics checks on the cabinet.

Run from the repo root: ``nice python bench/bench_sim.py [--repeat 3] [--cold-only] [--cli] [EXAMPLE ...]``.

* cold export: each example's first ``export_urdf`` + ``export_mjcf`` in a
  fresh process whose on-disk caches (``ADSL_CACHE_DIR``, ``XDG_CACHE_HOME``:
  the hull store and anything else :mod:`adsl.user_cache` keeps) are a new
  empty folder, after the program is evaluated and the exporters imported;
  per example: the time spent on collision pieces, the whole export, MuJoCo's
  first compile of the file (after importing it) and the pieces by kind. With
  ``--cli`` also ``adsl run X --export urdf,mjcf`` as a user runs it (another
  fresh cache): the whole run and its export step (target: <= 3 s per example);
* collision: the ``collision="auto"`` geoms of every example's parts, cold
  (decomposition cache emptied) and warm (cached), with the geoms by kind
  (target: cabinet cold < 2 s);
* mjcf: ``export_mjcf`` of every example, warm cache (median of ``--repeat``);
* physics: each MuJoCo check on the cabinet, after one warm-up call that pays
  for importing MuJoCo (target: sim_joint over all 4 joints < 3 s).

Figures are wall clock on whatever machine runs this; on a shared one they are noisy.
"""

from __future__ import annotations

import argparse
import glob
import os
import re
import runpy
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ["ADSL_CACHE_DIR"] = "off"  # "cold" means decomposed here, not read from an earlier run's store

from adsl.checks import check_constraints  # noqa: E402
from adsl.evaluate import evaluate  # noqa: E402
from adsl.export import collision as collision_module  # noqa: E402
from adsl.export import export_mjcf  # noqa: E402
from adsl.export.collision import geom_counts, part_geoms  # noqa: E402

CABINET_CHECKS = [
    {"kind": "sim_stands"},
    {"kind": "sim_joint", "name": "*"},
    {"kind": "sim_contains", "part": "drawer_upper/box", "at": {"drawer_upper": 0.25}},
    {"kind": "sim_contains", "part": "middle", "mode": "on", "at": {"door_left": 1.5, "door_right": 1.5}},
]


def _collision(scene):
    geoms = []
    for p in scene.parts:
        geoms += part_geoms(p.path, p.kind, p.primitive, p.vertices, p.faces, "auto")
    return geoms


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


_COLD = """
import json, os, runpy, sys, time
sys.path.insert(0, {root!r})
t0 = time.perf_counter()
from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf, urdf
scene = evaluate(runpy.run_path({path!r})["scene"])
spent = [0.0]
part_geoms = urdf.part_geoms

def timed_part_geoms(*args):  # the time the exporters spend on collision pieces
    t = time.perf_counter()
    try:
        return part_geoms(*args)
    finally:
        spent[0] += time.perf_counter() - t

urdf.part_geoms = timed_part_geoms
tmp = {tmp!r}
t1 = time.perf_counter()
export_urdf(scene, os.path.join(tmp, "urdf", "robot.urdf"))
export_mjcf(scene, os.path.join(tmp, "mjcf", "robot.xml"))
t2 = time.perf_counter()
import mujoco
t3 = time.perf_counter()
mujoco.MjModel.from_xml_path(os.path.join(tmp, "mjcf", "robot.xml"))
t4 = time.perf_counter()
side = json.load(open(os.path.join(tmp, "mjcf", "robot.joint_states.json")))
print(json.dumps({{"collision": spent[0], "export": t2 - t1, "compile": t4 - t3, "pieces": side["collision"],
                  "incomplete": side["collision_incomplete"]}}))
"""

_CLI_EXPORT = re.compile(r"exporting [a-z, ]+ \(([0-9.]+) s\)")


def _cold_env(cache: str) -> dict[str, str]:
    """The environment of a cold run: every on-disk cache adsl reads (the hull store and
    anything else under :mod:`adsl.user_cache`) in a fresh empty folder."""
    env = {k: v for k, v in os.environ.items() if k not in ("ADSL_CACHE_DIR", "XDG_CACHE_HOME")}
    return {**env, "ADSL_CACHE_DIR": cache, "XDG_CACHE_HOME": cache, "PYTHONPATH": str(ROOT)}


def cold_exports(examples: list[str], cli: bool) -> None:
    """One fresh process per example, its caches in a new empty folder: the first
    ``export_urdf`` + ``export_mjcf`` a new user pays, and the first MuJoCo compile of it."""
    import json
    import subprocess

    head = f"{'example':<16} {'collision s':>11} {'export s':>9} {'compile s':>9}"
    print(head + (f" {'adsl run s':>10} {'its export s':>12}" if cli else "") + "  pieces")
    for path in examples:
        name = os.path.basename(path)[:-3]
        with tempfile.TemporaryDirectory(prefix="adsl-cold-") as tmp:
            cache = os.path.join(tmp, "cache")
            out = subprocess.run(
                [sys.executable, "-c", _COLD.format(root=str(ROOT), path=path, tmp=tmp)],
                env=_cold_env(cache),
                capture_output=True,
                text=True,
                timeout=600,
            )
            if out.returncode != 0:
                print(f"{name:<16} error: {out.stderr.strip()[-300:]}")
                continue
            row = json.loads(out.stdout.strip().splitlines()[-1])
            line = f"{name:<16} {row['collision']:>11.2f} {row['export']:>9.2f} {row['compile']:>9.2f}"
            if cli:
                line += _cli_run(path, tmp)
            kinds = ", ".join(f"{n} {k}" for k, n in row["pieces"].items())
            late = f"  (timed out: {', '.join(row['incomplete'])})" if row["incomplete"] else ""
            print(f"{line}  {kinds}{late}", flush=True)
    print()


def _cli_run(path: str, tmp: str) -> str:
    """``adsl run PATH --export urdf,mjcf`` with a second fresh cache: (whole run, its export step)."""
    import subprocess

    t0 = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "adsl_mcp.cli", "run", path, "--out", os.path.join(tmp, "run"), "--export", "urdf,mjcf"],
        env=_cold_env(os.path.join(tmp, "cli-cache")),
        capture_output=True,
        text=True,
        timeout=600,
    )
    took = time.perf_counter() - t0
    found = _CLI_EXPORT.search(out.stdout + out.stderr)
    return f" {took:>10.2f} {float(found.group(1)) if found else float('nan'):>12.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cold-only", action="store_true", help="only the cold export table")
    parser.add_argument("--cli", action="store_true", help="also time `adsl run X --export urdf,mjcf`, cold")
    parser.add_argument("examples", nargs="*", help="example names (default: all)")
    args = parser.parse_args()
    examples = sorted(glob.glob(str(ROOT / "examples" / "*.py")))
    if args.examples:
        examples = [p for p in examples if os.path.basename(p)[:-3] in args.examples]
    cold_exports(examples, args.cli)
    if args.cold_only:
        return
    scenes = {os.path.basename(p)[:-3]: evaluate(runpy.run_path(p)["scene"]) for p in examples}
    _collision(scenes["chair"])  # imports (manifold3d, numpy paths) out of the first row
    print(f"{'example':<16} {'parts':>5} {'cold s':>7} {'warm ms':>8} {'mjcf ms':>8}  geoms")
    with tempfile.TemporaryDirectory() as tmp:
        for name, scene in scenes.items():
            collision_module._CACHE.clear()
            cold, geoms = _timed(lambda s=scene: _collision(s))
            warm, _ = _timed(lambda s=scene: _collision(s))
            mjcf = statistics.median(
                _timed(lambda s=scene, n=name: export_mjcf(s, os.path.join(tmp, n, "robot.xml")))[0]
                for _ in range(args.repeat)
            )
            kinds = ", ".join(f"{n} {k}" for k, n in geom_counts(geoms).items())
            print(f"{name:<16} {len(scene.parts):>5} {cold:>7.2f} {warm * 1000:>8.1f} {mjcf * 1000:>8.1f}  {kinds}")
    cabinet = scenes["cabinet"]
    warm_up, _ = _timed(lambda: check_constraints(cabinet, [CABINET_CHECKS[0]], defaults=False))
    print(f"\nphysics on the cabinet (first call, importing MuJoCo: {warm_up:.2f} s)")
    print(f"{'check':<52} {'median s':>9} {'best s':>7}  verdict")
    for constraint in CABINET_CHECKS:
        runs = [
            _timed(lambda c=constraint: check_constraints(cabinet, [c], defaults=False)) for _ in range(args.repeat)
        ]
        times = [t for t, _ in runs]
        verdict = runs[-1][1].verdicts[0]
        label = ", ".join(f"{k}={v}" for k, v in constraint.items() if k != "kind")
        print(
            f"{constraint['kind'] + ' ' + label:<52} {statistics.median(times):>9.2f} {min(times):>7.2f}  "
            f"{'pass' if verdict.passed else 'FAIL'}"
        )


if __name__ == "__main__":
    main()
