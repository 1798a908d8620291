"""Export benchmark: GLB, OBJ, STL, PLY and URDF bundles of typical assets.

Run from the repo root: ``python bench/bench_export.py [--repeat 5]``.
Each asset is evaluated once (evaluation is cached and timed separately);
every export then writes a fresh file into a temporary directory. The table
gives the median and best wall-clock time of ``--repeat`` runs and the size
of what was written (the URDF column includes its link meshes and the lint
pass, which re-reads every mesh).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import _export_programs as programs  # noqa: E402

from adsl.evaluate import evaluate  # noqa: E402
from adsl.export import export_glb, export_mesh, export_urdf  # noqa: E402

CASES = {
    "TableWithBooks": programs.table_with_books,
    "Cabinet (4 joints)": programs.cabinet,
    "500-part grid": lambda: programs.grid_assembly(500),
}

FORMATS = {
    "glb": lambda scene, d: export_glb(scene, os.path.join(d, "a.glb")),
    "obj": lambda scene, d: export_mesh(scene, os.path.join(d, "a.obj")),
    "stl": lambda scene, d: export_mesh(scene, os.path.join(d, "a.stl")),
    "ply": lambda scene, d: export_mesh(scene, os.path.join(d, "a.ply")),
    "urdf": lambda scene, d: export_urdf(scene, os.path.join(d, "a.urdf")),
}


def _size(directory: str) -> int:
    return sum(f.stat().st_size for f in Path(directory).rglob("*") if f.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"{'asset':<20} {'parts':>5} {'tris':>7} {'format':<6} {'median ms':>10} {'best ms':>9} {'bytes':>10}")
    for name, make in CASES.items():
        t0 = time.perf_counter()
        scene = evaluate(make())
        evaluation = (time.perf_counter() - t0) * 1000
        print(f"{name:<20} {len(scene.parts):>5} {scene.triangle_count:>7} {'(eval)':<6} {evaluation:>10.1f}")
        for fmt, export in FORMATS.items():
            times, size = [], 0
            for _ in range(args.repeat):
                with tempfile.TemporaryDirectory() as d:
                    t0 = time.perf_counter()
                    export(scene, d)
                    times.append((time.perf_counter() - t0) * 1000)
                    size = _size(d)
            print(f"{'':<20} {'':>5} {'':>7} {fmt:<6} {statistics.median(times):>10.1f} {min(times):>9.1f} {size:>10}")


if __name__ == "__main__":
    main()
