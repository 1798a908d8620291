"""Viewer cost by scene size: manifest build (Python), payload, page ready time.

For scenes of growing triangle count (a grid of spheres on a hinged panel),
measures the time to build the viewer manifest, its JSON size, and, when
Chromium and playwright-core are present, the time from navigation to the
first drawn frame in headless Chromium (SwiftShader, so a CPU-only lower
bound on a real GPU). Each figure is the median of --repeat runs.

    python bench/bench_viewer.py [--repeat 3] [--sizes 1000,10000,100000,400000]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from adsl.scene import JointSpec, Link, Part, Scene  # noqa: E402
from adsl_mcp.viewer.manifest import viewer_manifest  # noqa: E402


def scene_with(triangles: int) -> Scene:
    """Spheres of ~1280 triangles on a hinged panel, about ``triangles`` in all."""
    import trimesh

    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.04)
    count = max(1, round(triangles / len(ball.faces)))
    side = int(np.ceil(np.sqrt(count)))
    parts = []
    for i in range(count):
        x, y = divmod(i, side)
        v = ball.vertices + (x * 0.1, y * 0.1, 0.06)
        parts.append(Part(f"panel/ball_{i}", "panel", v, ball.faces, color=(0.2, 0.5, 0.8), kind="sphere"))
    hinge = JointSpec("panel", "revolute", "base", "panel", np.eye(4), (0, 1, 0), limit=(0.0, 1.0), path="panel")
    return Scene("bench", tuple(parts), links=(Link("base", ""), Link("panel", "panel", "panel")), joints=(hinge,))


def page_ready_ms(url: str, tmp: Path) -> float | None:
    plan = tmp / "plan.json"
    plan.write_text(
        json.dumps(
            {
                "url": url,
                "steps": [
                    {"op": "wait", "expr": "window.adslViewer && window.adslViewer.ready", "timeout": 120000},
                    {"op": "eval", "name": "ready_ms", "expr": "adslViewer.readyAt"},
                ],
            }
        )
    )
    proc = subprocess.run(
        ["node", str(ROOT / "tests" / "viewer_driver.mjs"), str(plan)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    out = json.loads(proc.stdout or "{}")
    return out.get("ready_ms") if not out.get("errors") else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--sizes", default="1000,10000,100000,400000")
    args = ap.parse_args()
    browser = (
        Path("/usr/bin/chromium").exists()
        and shutil.which("node")
        and (ROOT / "node_modules" / "playwright-core").is_dir()
    )

    import uvicorn

    from adsl_mcp.viewer.server import single_scene_lookup, viewer_app
    from adsl_mcp.viewer.sources import StaticSource

    print(f"{'triangles':>10} {'parts':>6} {'manifest ms':>12} {'JSON MB':>8} {'page ready ms':>14}")
    for n in (int(s) for s in args.sizes.split(",")):
        scene = scene_with(n)
        build = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            manifest = viewer_manifest(scene)
            build.append((time.perf_counter() - t) * 1000)
        size = len(json.dumps(manifest, separators=(",", ":"))) / 1e6
        ready = "-"
        if browser:
            config = uvicorn.Config(
                viewer_app(single_scene_lookup(StaticSource(scene, "bench"))), port=0, log_level="error"
            )
            server = uvicorn.Server(config)
            thread = threading.Thread(target=server.run, daemon=True)
            thread.start()
            while not server.started:
                time.sleep(0.05)
            port = server.servers[0].sockets[0].getsockname()[1]
            with tempfile.TemporaryDirectory() as tmp:
                times = [page_ready_ms(f"http://127.0.0.1:{port}/view/bench/", Path(tmp)) for _ in range(args.repeat)]
            server.should_exit = True
            thread.join(10)
            times = [t for t in times if t is not None]
            ready = f"{statistics.median(times):.0f}" if times else "failed"
        print(
            f"{scene.triangle_count:>10} {len(scene.parts):>6} {statistics.median(build):>12.1f} {size:>8.2f} {ready:>14}"
        )


if __name__ == "__main__":
    main()
