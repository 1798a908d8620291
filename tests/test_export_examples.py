"""Every shipped example program exports to every format and passes the tools."""

from __future__ import annotations

import glob
import json
import os
import runpy
import shutil
import subprocess

import pytest

from adsl.core import Asset
from adsl.evaluate import evaluate
from adsl.export import export_glb, export_mesh, export_urdf, lint_urdf

# slow: every example to every format, validated: 29-88 s a test
pytestmark = pytest.mark.slow

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = sorted(glob.glob(os.path.join(ROOT, "examples", "*.py")))
NODE = shutil.which("node") is not None and os.path.isdir(os.path.join(ROOT, "node_modules", "gltf-validator"))


def _asset(path: str) -> Asset:
    ns = runpy.run_path(path)
    found = [v for v in ns.values() if isinstance(v, Asset)]
    asset = ns.get("scene") if isinstance(ns.get("scene"), Asset) else (found[-1] if found else None)
    if asset is None:
        pytest.skip(f"{os.path.basename(path)} defines no Asset")
    return asset


@pytest.mark.skipif(not EXAMPLES, reason="no example programs in examples/")
@pytest.mark.parametrize("path", EXAMPLES, ids=[os.path.basename(p)[:-3] for p in EXAMPLES])
def test_example_exports_everywhere(tmp_path, path):
    scene = evaluate(_asset(path))
    glb = export_glb(scene, tmp_path / "a.glb")
    for suffix in (".obj", ".stl", ".ply"):
        assert os.path.getsize(export_mesh(scene, tmp_path / f"a{suffix}")) > 0
    urdf = export_urdf(scene, tmp_path / "a.urdf")
    assert lint_urdf(urdf)["joints"] == sum(j.joint_type != "fixed" for j in scene.joints)
    if shutil.which("check_urdf"):
        run = subprocess.run(["check_urdf", urdf], capture_output=True, text=True, timeout=30)
        assert run.returncode == 0, run.stdout + run.stderr
    mujoco = pytest.importorskip("mujoco")
    mujoco.MjModel.from_xml_path(urdf)
    if NODE:
        run = subprocess.run(["node", os.path.join(ROOT, "tests", "validate_gltf.mjs"), glb],
                             capture_output=True, text=True, timeout=60)
        report = json.loads(run.stdout)
        assert report["errors"] == 0 and report["warnings"] == 0, report
