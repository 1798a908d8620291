"""Benchmark: does hiding SciPy while pyrender imports pay for itself?

A render-only worker declares itself so (``adsl.render._gl.declare_render_only``)
and pyrender's trimesh then loads as where SciPy is not installed. Each timed
run is a fresh ``python`` that imports pyrender through ``load_pyrender``, with
and without the declaration, alternating; medians of wall time.

    python bench/bench_pyrender_import.py [--repeat 7]

Keep the hook (adsl/render/_gl.py) only while "hidden" is clearly faster.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
CODE = (
    "from adsl.render._gl import declare_render_only, load_pyrender\n"
    "{declare}load_pyrender()\n"
    "import sys; assert ('scipy' in sys.modules) == {scipy}\n"
)


def once(hidden: bool) -> float:
    code = CODE.format(declare="declare_render_only()\n" if hidden else "", scipy=not hidden)
    env = dict(os.environ, PYTHONPATH=ROOT)
    started = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    once(True), once(False)  # the page cache
    times: dict[bool, list[float]] = {True: [], False: []}
    for _ in range(args.repeat):
        for hidden in (True, False):
            times[hidden].append(once(hidden))
    hidden, shown = statistics.median(times[True]), statistics.median(times[False])
    print(
        f"import pyrender, SciPy hidden: {hidden:.3f} s; SciPy loaded: {shown:.3f} s (medians of {args.repeat}); "
        f"the hook saves {shown - hidden:.3f} s"
    )


if __name__ == "__main__":
    main()
