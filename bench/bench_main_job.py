"""Benchmark: the README's main job, cold, against a bare pyrender turntable.

Run from the repo root::

    python bench/bench_main_job.py [--repeat 5] [--sizes 512,1024] [--programs table,plate,shelf] [--json PATH]

Each timed run is a fresh process:
``adsl run PROGRAM --out OUT --render --export glb,urdf --size SIZE -q``
(a new temporary ``--out`` every time), alternating in the same loop with
the floor, ``bench/_floor_render.py``: a fresh ``python`` that imports
pyrender, draws the same meshes from the same 8 cameras with shadows and
writes 8 PNGs. The meshes, cameras and key lights are computed once up front
(the program evaluated here, framed as ``floor()`` in ``bench_render.py``
does). Untimed first: ``compileall`` of our modules (an installed package
is compiled), one run of each program (the page cache, and the stored
convex decompositions an earlier run of the same program leaves, see
``adsl/export/hull_store.py``) and one floor run. Medians of wall time; the box
is shared and noisy. Exit status 0 when every target is met, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import runpy
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np

from adsl.evaluate import as_scene
from adsl.render._scene import ground_radii
from adsl.render.camera import frame_points, look_at, orbit_azimuths, orbit_direction

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROGRAMS = {  # key: (label, path from the repo root)
    "table": ("TableWithBooks", "examples/table_with_books.py"),
    "plate": ("Plate100Holes", "bench/programs/plate_100_holes.py"),
    "shelf": ("Shelf50Wheel", "bench/programs/shelf_50_wheel.py"),
}
FLOOR_SCRIPT = os.path.join(ROOT, "bench", "_floor_render.py")
RATIO_TARGET = 1.3


def target(key: str, size: int) -> tuple[float | None, float | None]:
    """(seconds, ratio to the floor) that a row must stay within; None: no target."""
    if size == 1024:
        return (2.0, RATIO_TARGET) if key == "table" else (2.5, None)
    if size == 512:
        return 1.5, None
    return None, None


def save_floor_input(path: str, npz: str) -> tuple[int, int]:
    """Evaluate the program here and save what the floor draws; (parts, triangles)."""
    scene = as_scene(runpy.run_path(path)["scene"])
    framing = frame_points(np.vstack([p.vertices for p in scene.parts]))
    cameras, keys = [], []
    for az in orbit_azimuths(8):
        eye = framing.center + framing.distance * orbit_direction(az, 15.0)
        light = framing.center + framing.distance * orbit_direction(az + 22.5, 50.0)
        cameras.append(look_at(eye, framing.center))
        keys.append(look_at(light, framing.center))
    z, _, r1 = ground_radii(scene)
    arrays = {f"v{i}": p.vertices for i, p in enumerate(scene.parts)}
    arrays.update({f"f{i}": p.faces for i, p in enumerate(scene.parts)})
    np.savez(
        npz,
        **arrays,
        rgba=np.array([[*p.color, p.alpha] for p in scene.parts], dtype=np.float64),
        cameras=np.array(cameras),
        keys=np.array(keys),
        ground=np.array([z, r1]),
        lens=np.array([framing.yfov, framing.znear, framing.zfar]),
    )
    return len(scene.parts), scene.triangle_count


def wall(cmd: list[str], ok: tuple[int, ...] = (0,)) -> float:
    """Seconds to run ``cmd`` to completion; a failed run stops the bench."""
    t = time.perf_counter()
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    seconds = time.perf_counter() - t
    if done.returncode not in ok:
        sys.exit(f"failed ({done.returncode}): {' '.join(cmd)}\n{done.stdout}{done.stderr}")
    return seconds


def ours(path: str, size: int, tmp: str) -> float:
    out = tempfile.mkdtemp(prefix="ours-", dir=tmp)
    cmd = [
        sys.executable,
        "-m",
        "adsl_mcp.cli",
        "run",
        path,
        "--out",
        out,
        "--render",
        "--export",
        "glb,urdf",
        "--size",
        str(size),
        "-q",
    ]
    return wall(cmd, ok=(0, 3))  # 3: a default check failed, the outputs are all written


def bare(npz: str, size: int, tmp: str) -> float:
    return wall([sys.executable, FLOOR_SCRIPT, npz, str(size), tempfile.mkdtemp(prefix="floor-", dir=tmp)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sizes", default="512,1024", help="comma-separated view sizes")
    parser.add_argument(
        "--programs", default=",".join(PROGRAMS), help="comma-separated subset of " + ",".join(PROGRAMS)
    )
    parser.add_argument("--json", metavar="PATH", help="write the results here")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s]
    keys = [k for k in args.programs.split(",") if k]
    unknown = sorted(set(keys) - set(PROGRAMS))
    if unknown or not keys or not sizes or args.repeat < 1:
        parser.error(f"unknown programs {unknown}" if unknown else "need a program, a size and --repeat >= 1")

    rows, missed = [], []
    with tempfile.TemporaryDirectory(prefix="bench-main-job-") as tmp:
        inputs = {}
        for key in keys:
            npz = os.path.join(tmp, f"{key}.npz")
            inputs[key] = (npz, *save_floor_input(os.path.join(ROOT, PROGRAMS[key][1]), npz))
        # Compiled modules, as an installed package has them (an editable
        # install under PYTHONDONTWRITEBYTECODE would compile them in every process).
        subprocess.run([sys.executable, "-m", "compileall", "-q", "adsl", "adsl_mcp"], cwd=ROOT, check=True)
        for key in keys:  # untimed: warm the page cache, and store the program's convex decompositions
            ours(PROGRAMS[key][1], sizes[0], tmp)  # as a user's earlier run of it would have
        bare(inputs[keys[0]][0], sizes[0], tmp)
        for key in keys:
            label, path = PROGRAMS[key]
            npz, parts, tris = inputs[key]
            for size in sizes:
                # Alternate so both sides see the same background load.
                times_ours, times_floor = [], []
                for _ in range(args.repeat):
                    times_ours.append(ours(path, size, tmp))
                    times_floor.append(bare(npz, size, tmp))
                med_ours, med_floor = statistics.median(times_ours), statistics.median(times_floor)
                ratio = med_ours / med_floor
                seconds, max_ratio = target(key, size)
                verdict = None
                if seconds is not None:
                    reasons = [f"{med_ours:.2f} s > {seconds} s"] if med_ours > seconds else []
                    if max_ratio is not None and ratio > max_ratio:
                        reasons.append(f"{ratio:.2f}x > {max_ratio}x the floor")
                    verdict = not reasons
                    missed += [f"{label}@{size}: {r}" for r in reasons]
                rows.append(
                    {
                        "program": key,
                        "label": label,
                        "path": path,
                        "parts": parts,
                        "triangles": tris,
                        "size": size,
                        "ours": times_ours,
                        "floor": times_floor,
                        "ours_median": med_ours,
                        "floor_median": med_floor,
                        "ratio": ratio,
                        "target_s": seconds,
                        "target_ratio": max_ratio,
                        "pass": verdict,
                    }
                )

    print(f"median of {args.repeat} cold runs (fresh processes), wall seconds")
    print("ours:  adsl run PROGRAM --out OUT --render --export glb,urdf --size SIZE -q")
    print("floor: python bench/_floor_render.py (import pyrender, 8 views with shadows, 8 PNGs)\n")
    header = (
        f"{'program':<15} {'parts':>5} {'tris':>6} {'size':>5} {'ours s':>7} {'floor s':>7} "
        f"{'ratio':>6} {'<=1.3x':>6}  {'target':<18} {'result':<6}"
    )
    print(header)
    print("-" * len(header))
    for r in rows:
        goal = "-" if r["target_s"] is None else f"<= {r['target_s']} s"
        if r["target_ratio"] is not None:
            goal += f", <= {r['target_ratio']}x"
        result = "-" if r["pass"] is None else ("PASS" if r["pass"] else "FAIL")
        print(
            f"{r['label']:<15} {r['parts']:>5} {r['triangles']:>6} {r['size']:>5} {r['ours_median']:>7.2f} "
            f"{r['floor_median']:>7.2f} {r['ratio']:>6.2f} {'yes' if r['ratio'] <= RATIO_TARGET else 'no':>6}  "
            f"{goal:<18} {result:<6}"
        )
    print()
    print("targets met" if not missed else "targets missed: " + "; ".join(missed))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"repeat": args.repeat, "rows": rows, "targets_met": not missed, "missed": missed}, fh, indent=2)
    sys.exit(1 if missed else 0)


if __name__ == "__main__":
    main()
