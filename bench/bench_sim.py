"""Simulation benchmark: collision geometry per example, MJCF export, physics checks on the cabinet.

Run from the repo root: ``nice python bench/bench_sim.py [--repeat 3]``.

* cold export: each example's first ``export_urdf`` + ``export_mjcf`` in a
  fresh process (hull store off, so every decomposition runs), after the
  program is evaluated and the exporters imported: what ``adsl run ...
  --export urdf,mjcf`` pays on a new machine (target: <= 3 s per example);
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
import os, runpy, sys, tempfile, time
sys.path.insert(0, {root!r})
from adsl.evaluate import evaluate
from adsl.export import export_mjcf, export_urdf
scene = evaluate(runpy.run_path({path!r})["scene"])
with tempfile.TemporaryDirectory() as tmp:
    t0 = time.perf_counter()
    export_urdf(scene, os.path.join(tmp, "urdf", "robot.urdf"))
    export_mjcf(scene, os.path.join(tmp, "mjcf", "robot.xml"))
    print(time.perf_counter() - t0)
"""


def cold_exports(examples: list[str]) -> None:
    import subprocess

    print(f"{'example':<16} {'cold urdf+mjcf s':>17}")
    env = {**os.environ, "ADSL_CACHE_DIR": "off", "PYTHONPATH": str(ROOT)}
    for path in examples:
        out = subprocess.run([sys.executable, "-c", _COLD.format(root=str(ROOT), path=path)], env=env,
                             capture_output=True, text=True, timeout=600)
        took = out.stdout.strip().splitlines()[-1] if out.returncode == 0 else "error: " + out.stderr[-200:]
        print(f"{os.path.basename(path)[:-3]:<16} {float(took) if took[0].isdigit() else took:>17}")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cold-only", action="store_true", help="only the cold export table")
    args = parser.parse_args()
    examples = sorted(glob.glob(str(ROOT / "examples" / "*.py")))
    cold_exports(examples)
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
        runs = [_timed(lambda c=constraint: check_constraints(cabinet, [c], defaults=False))
                for _ in range(args.repeat)]
        times = [t for t, _ in runs]
        verdict = runs[-1][1].verdicts[0]
        label = ", ".join(f"{k}={v}" for k, v in constraint.items() if k != "kind")
        print(f"{constraint['kind'] + ' ' + label:<52} {statistics.median(times):>9.2f} {min(times):>7.2f}  "
              f"{'pass' if verdict.passed else 'FAIL'}")


if __name__ == "__main__":
    main()
