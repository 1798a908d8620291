"""Every shipped example program exports to every format and passes the tools."""

from __future__ import annotations

import glob
import json
import os
import runpy
import shutil
import subprocess

import numpy as np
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
        run = subprocess.run(
            ["node", os.path.join(ROOT, "tests", "validate_gltf.mjs"), glb], capture_output=True, text=True, timeout=60
        )
        report = json.loads(run.stdout)
        assert report["errors"] == 0 and report["warnings"] == 0, report


@pytest.mark.parametrize("path", EXAMPLES, ids=[os.path.basename(p)[:-3] for p in EXAMPLES])
def test_every_part_of_every_example_says_what_it_is_made_of(path):
    scene = evaluate(_asset(path))
    unset = [p.path for p in scene.parts if p.material is None and p.density is None]
    assert not unset, unset


def test_the_cabinet_doors_swing_to_their_limit_without_entering_the_carcass():
    from adsl.checks.geometry import Geometry

    scene = evaluate(_asset(os.path.join(ROOT, "examples", "cabinet.py")))
    for door in ("door_left", "door_right"):
        (joint,) = [j for j in scene.joints if j.name == door]
        moving = [i for i, p in enumerate(scene.parts) if p.link == door]
        fixed = [i for i, p in enumerate(scene.parts) if p.link == scene.parts[0].link]
        assert moving and fixed
        for angle in np.linspace(joint.limit[0], joint.limit[1], 13):
            geo = Geometry(scene.posed({door: float(angle)}))
            worst = max(geo.overlap(i, j)[0] for i in moving for j in fixed)
            assert worst <= 1e-9, (door, angle, worst)  # m^3: not a cubic millimetre shared


@pytest.mark.parametrize("path", EXAMPLES, ids=[os.path.basename(p)[:-3] for p in EXAMPLES])
def test_no_example_needs_coacd(path, monkeypatch):
    """Every example's collision pieces come from its parts' construction (boxes, lathe rings,
    prism layers, glyph hulls, slabs): none is left to the slow, coarse decomposition."""
    from adsl.export import collision
    from adsl.export.urdf import build_model

    monkeypatch.setattr(collision, "_CACHE", collision.OrderedDict())
    monkeypatch.setenv("ADSL_CACHE_DIR", "off")
    monkeypatch.setattr(collision, "_raw_pieces", lambda *a: pytest.fail(f"CoACD ran on {os.path.basename(path)}"))
    model = build_model(evaluate(_asset(path)))
    assert not model.collision_incomplete
