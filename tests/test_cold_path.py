"""The cold `adsl run` path: what each process imports, and which worker does what.

Speed itself is measured in bench/bench_main_job.py; these tests pin the
behaviour that speed rests on, so a change that loses it fails here.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
import threading
import time
from collections import OrderedDict
from pathlib import Path

import pytest

from adsl import Asset, Cube
from adsl.evaluate import evaluate
from adsl_mcp.postpool import PostPool, _Worker

# slow: fresh interpreters measure what each entry point imports
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


def _modules_after(code: str) -> set[str]:
    """The modules a fresh interpreter holds after running ``code``."""
    out = subprocess.run([sys.executable, "-c", f"{code}\nimport sys; print(' '.join(sys.modules))"],
                         cwd=ROOT, capture_output=True, text=True, check=True)  # fmt: skip
    return set(out.stdout.split())


def _third_party(loaded: set[str]) -> set[str]:
    """The top-level third-party packages among ``loaded``, less what the interpreter starts with
    (private helper modules such as ``_sysconfigdata_*`` left out: a library shows by its package)."""
    start = _modules_after("pass")
    tops = {m.split(".")[0] for m in loaded - start}
    ours = ("adsl", "adsl_mcp")
    return {m for m in tops if m not in sys.stdlib_module_names and m not in ours and not m.startswith("_")}


# A scene-decoding process (the server, the CLI, a worker before its first job) runs
# adsl/__init__, which imports the modelling API: our own modules, numpy and the geometry
# kernel's extension. Each further library here would be paid by every such process.
FRONT_DOOR_LIBRARIES = {"numpy", "manifold3d"}


def test_the_front_door_loads_no_library_but_numpy_and_the_geometry_kernel():
    assert _third_party(_modules_after("import adsl")) == FRONT_DOOR_LIBRARIES


def test_decoding_a_scene_loads_no_more_than_the_front_door():
    loaded = _modules_after("import adsl.scene, adsl.scene_decode, adsl.choices")
    assert _third_party(loaded) == FRONT_DOOR_LIBRARIES


def test_the_cli_and_its_app_never_load_the_mcp_sdk_the_renderer_or_the_mesh_and_physics_libraries():
    loaded = _modules_after("import adsl_mcp.cli, adsl_mcp.app, adsl_mcp.pipeline, adsl_mcp.postpool")
    assert not {m for m in loaded if m == "mcp" or m.startswith("mcp.")}
    assert not _third_party(loaded) & {"trimesh", "scipy", "pyrender", "OpenGL", "fontTools", "coal", "mujoco"}
    assert not loaded & {"adsl.render._gl", "adsl.checks.geometry", "adsl.evaluate"}


def test_the_package_still_gives_the_whole_api_and_its_submodules():
    out = subprocess.run(
        [sys.executable, "-c",
         "from adsl import *\nimport adsl, adsl.core\nfrom adsl import derived, select\n"
         "assert Cube is adsl.core.Cube and adsl.__all__ == adsl.core.__all__\n"
         "assert derived.__name__ == 'adsl.derived' and select.__name__ == 'adsl.select'\n"
         "assert set(adsl.core.__all__) <= set(dir(adsl))\n"
         "try:\n    adsl.no_such_name\nexcept AttributeError as e:\n    print(e)\n"],
        cwd=ROOT, capture_output=True, text=True, check=True)  # fmt: skip
    assert "no attribute 'no_such_name'" in out.stdout


def test_a_urdf_and_mjcf_export_loads_no_mesh_library(tmp_path):
    loaded = _modules_after(
        "import runpy\nfrom adsl.evaluate import as_scene\nfrom adsl.export import export_mjcf, export_urdf\n"
        "s = as_scene(runpy.run_path('examples/cabinet.py')['scene'])\n"
        f"export_urdf(s, {str(tmp_path / 'u' / 'r.urdf')!r}); export_mjcf(s, {str(tmp_path / 'm' / 'r.xml')!r})"
    )
    assert (tmp_path / "u" / "r.urdf").exists() and (tmp_path / "m" / "r.xml").exists()
    assert "trimesh" not in loaded and "scipy" not in loaded


def test_the_sandbox_zygote_does_not_preload_trimesh():
    from adsl_mcp.sandbox.zygote import PRELOAD

    assert "trimesh" not in PRELOAD and "scipy" not in PRELOAD


def test_a_render_only_process_imports_pyrender_without_scipy_and_still_renders():
    code = (
        "from adsl.render._gl import declare_render_only, load_pyrender\n"
        "declare_render_only(); load_pyrender()\nimport sys\n"
        "assert not [m for m in sys.modules if m.startswith('scipy')], 'scipy loaded'\n"
        "import scipy.ndimage  # SciPy itself stays importable\n"
        "from adsl import Asset, Cube\nfrom adsl.render import render_views\n"
        "a = Asset('a'); a.attach_part('b', Cube((0.2, 0.2, 0.2), center=(0, 0, 0.1)))\n"
        "for mode in ('shaded', 'parts', 'depth'):\n"
        "    v = render_views(a, views=2, size=64, mode=mode); assert v.images[0].shape == (64, 64, 3)\n"
        "print('rendered')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    if "EGL could not be set up" in out.stderr:
        pytest.skip("no EGL driver on this machine")
    assert out.returncode == 0, out.stderr[-2000:]
    assert "rendered" in out.stdout


class _Alive:
    """A stand-in for a worker's Popen: the routing policy only asks whether it lives."""

    pid = 0

    @staticmethod
    def poll():
        return None


def _idle_pool(*warms: frozenset, starting: tuple[frozenset, ...] = ()) -> tuple[PostPool, list[_Worker]]:
    pool = PostPool(len(warms) + len(starting))
    workers = [_Worker(_Alive(), OrderedDict(), warm) for warm in warms]
    pool._idle = list(workers)
    pool._count = len(warms) + len(starting)
    pool._starting = list(starting)
    return pool, workers


def test_routing_sends_renders_to_the_gl_worker_and_the_rest_elsewhere():
    checks, gl = frozenset({"checks"}), frozenset({"gl"})
    pool, (checker, renderer) = _idle_pool(checks, gl)
    checker.recent["scene"] = None  # it ran the default checks, so it holds the scene
    assert pool._acquire("scene", "gl") is renderer
    pool._idle.append(renderer)
    assert pool._acquire("scene", "checks") is checker


def test_a_render_only_worker_never_gets_a_check_or_an_export():
    pool, _ = _idle_pool(frozenset({"gl"}))
    got: list = []
    waiter = threading.Thread(target=lambda: got.append(pool._acquire("s", "checks")), daemon=True)
    waiter.start()
    time.sleep(0.2)
    assert got == []  # the pool is full and the only idle worker renders alone: wait
    other = _Worker(_Alive(), OrderedDict(), frozenset({"checks", "gl"}))
    pool._release(other)
    waiter.join(5)
    assert got == [other]


def test_a_call_waits_for_the_worker_starting_for_it_rather_than_take_another():
    pool, (renderer,) = _idle_pool(frozenset({"gl"}), starting=(frozenset({"checks"}),))
    assert pool._acquire("s", "gl") is renderer  # warmed for it: taken at once
    pool._idle.append(renderer)
    got: list = []
    waiter = threading.Thread(target=lambda: got.append(pool._acquire("s", "checks")), daemon=True)
    waiter.start()
    time.sleep(0.2)
    assert got == []
    checker = _Worker(_Alive(), OrderedDict(), frozenset({"checks"}))
    with pool._cond:
        pool._starting.clear()
    pool._release(checker)
    waiter.join(5)
    assert got == [checker]


def test_started_workers_split_the_work_for_real(tmp_path):
    """Two real workers, one per kind: checks and exports on one, the render on the other."""
    asset = Asset("box")
    asset.attach_part("body", Cube((0.4, 0.2, 0.1), center=(0, 0, 0.05)))
    data = evaluate(asset).to_bytes()
    digest = hashlib.sha256(data).hexdigest()
    pool = PostPool(2)
    try:
        pool.start_workers(("checks",), ("gl",))
        deadline = time.monotonic() + 120
        while len(pool._idle) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert {w.warm for w in pool._idle} == {frozenset({"checks"}), frozenset({"gl"})}
        report = pool.call("default_checks", digest=digest, scene_bytes=data)
        assert report["passed"] is True
        pool.call("export", digest=digest, scene_bytes=data, format="glb", target=str(tmp_path / "a.glb"))
        assert (tmp_path / "a.glb").stat().st_size > 0
        by_kind = {w.warm: w for w in pool._idle}
        assert digest in by_kind[frozenset({"checks"})].recent
        assert digest not in by_kind[frozenset({"gl"})].recent
        try:
            meta = pool.call("render", digest=digest, scene_bytes=data, folder=str(tmp_path / "views"),
                             composite=True, params=dict(views=2, size=64))  # fmt: skip
        except Exception as exc:  # no EGL driver: the render-only worker says so
            if "EGL" in str(exc):
                pytest.skip("no EGL driver on this machine")
            raise
        assert meta["count"] == 2 and (tmp_path / "views" / "composite.png").exists()
        assert digest in {w.warm: w for w in pool._idle}[frozenset({"gl"})].recent
    finally:
        pool.close()
