"""The ``adsl`` CLI: run programs to a directory, list examples, delegate to the viewer."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from adsl_mcp import docs
from adsl_mcp.cli import main

# slow: the adsl command in subprocesses, with renders
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


def test_run_writes_program_scene_views_exports_and_report(tmp_path, capsys):
    checks = tmp_path / "constraints.json"
    checks.write_text(
        json.dumps(
            [
                {"id": "lid-hinge", "kind": "joint", "name": "lid", "type": "revolute"},
                {"id": "on-floor", "kind": "grounded"},
            ]
        )
    )
    out = tmp_path / "out"
    rc = main(
        [
            "run",
            str(ROOT / "examples" / "laptop"),
            "--out",
            str(out),
            "--render",
            "--size",
            "64",
            "--export",
            "glb,urdf,obj,stl,usd",
            "--check",
            str(checks),
            "-q",
        ]
    )
    assert rc == 0, capsys.readouterr()
    assert (out / "program.py").read_text() == docs.example_source("laptop")
    assert (out / "scene.adsl").stat().st_size > 0
    assert sorted(p.name for p in (out / "views").iterdir()) == [f"view_{i}.png" for i in range(8)]
    assert Image.open(out / "views" / "view_0.png").size == (64, 64)
    assert Image.open(out / "views.png").size[0] > 4 * 60
    assert (out / "scene.glb").read_bytes()[:4] == b"glTF"
    assert (out / "scene.obj").exists() and (out / "scene.stl").exists()
    assert "mtllib scene.mtl" in (out / "scene.obj").read_text()
    assert "newmtl" in (out / "scene.mtl").read_text()  # the OBJ's colours travel with it
    assert 'type="revolute"' in (out / "urdf" / "robot.urdf").read_text()
    from pxr import Usd, UsdPhysics

    stage = Usd.Stage.Open(str(out / "usd" / "robot.usdc"))  # the binary crate, as the MCP tool writes it
    assert UsdPhysics.RevoluteJoint(stage.GetPrimAtPath(f"{stage.GetDefaultPrim().GetPath()}/joints/lid"))
    report = json.loads((out / "report.json").read_text())
    ids = {v["id"] for v in report["verdicts"]}
    assert {"lid-hinge", "on-floor"} <= ids and any(i.startswith("default:") for i in ids)
    assert "checks: PASSED" in capsys.readouterr().out


def test_failed_program_exits_1_with_the_line(tmp_path, capsys):
    program = tmp_path / "bad.py"
    program.write_text("from adsl import *\nscene = Cube(-1)\n")
    assert main(["run", str(program), "--out", str(tmp_path / "o"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "DslArgumentError at line 2" in err and "scale must be > 0" in err
    assert (tmp_path / "o" / "program.py").exists() and not (tmp_path / "o" / "scene.adsl").exists()


def test_failed_constraint_exits_3(tmp_path, capsys):
    checks = tmp_path / "c.json"
    checks.write_text(json.dumps([{"id": "tall", "kind": "size", "part": "**", "axis": "z", "min": 5}]))
    assert main(["run", "chair", "--out", str(tmp_path / "o"), "--check", str(checks), "-q"]) == 3
    assert "FAIL" in capsys.readouterr().out


def test_usage_errors_exit_2(tmp_path, capsys):
    assert main(["run", "chair", "--out", str(tmp_path), "--export", "fbx"]) == 2
    assert "fbx" in capsys.readouterr().err
    assert main(["run", "no_such_program", "--out", str(tmp_path)]) == 2
    assert "examples:" in capsys.readouterr().err
    assert main(["run", "chair", "--out", str(tmp_path), "--timeout", "-1"]) == 2
    assert "timeout" in capsys.readouterr().err
    assert main(["examples", "chiar"]) == 2
    assert "Did you mean chair" in capsys.readouterr().err


def test_example_names_resolve_from_any_directory(tmp_path, monkeypatch):
    from adsl_mcp.cli import resolve_program

    monkeypatch.chdir(tmp_path)
    for spec in ("laptop", "laptop.py", "examples/laptop", "examples/laptop.py"):
        assert resolve_program(spec) == docs.examples_dir() / "laptop.py"
    (tmp_path / "laptop.py").write_text("scene = None\n")  # a local file wins
    assert resolve_program("laptop").resolve() == (tmp_path / "laptop.py").resolve()


def test_examples_lists_and_prints(capsys):
    assert main(["examples"]) == 0
    listed = capsys.readouterr().out
    for name in docs.example_names():
        assert name in listed
    assert len(docs.example_names()) >= 10
    assert main(["examples", "cabinet"]) == 0
    assert capsys.readouterr().out == docs.example_source("cabinet")


def test_console_entry_and_view_delegation():
    r = subprocess.run(
        [sys.executable, "-m", "adsl_mcp.cli", "view", "--help"], capture_output=True, text=True, cwd=ROOT, timeout=60
    )
    assert r.returncode == 0 and "view" in r.stdout
    r = subprocess.run(
        [sys.executable, "-m", "adsl_mcp.cli", "--help"], capture_output=True, text=True, cwd=ROOT, timeout=60
    )
    assert r.returncode == 0 and all(cmd in r.stdout for cmd in ("run", "examples", "view"))


def test_a_reader_that_stops_early_gets_no_traceback():
    """`adsl examples | head -1`: the pipe is closed under the CLI; it stops quietly."""
    import os

    read, write = os.pipe()
    os.close(read)  # every write now fails as it does once `head` has gone
    try:
        proc = subprocess.run([sys.executable, "-m", "adsl_mcp.cli", "examples"], cwd=ROOT, stdout=write,
                              stderr=subprocess.PIPE, timeout=60)  # fmt: skip
    finally:
        os.close(write)
    assert b"Traceback" not in proc.stderr and proc.returncode == 1, proc.stderr[-500:]


def test_picture_option_hands_an_image_to_the_program(tmp_path, capsys):
    from adsl.scene import Scene

    Image.new("RGB", (40, 30), (10, 200, 30)).save(tmp_path / "photo.png")
    program = tmp_path / "painting.py"
    program.write_text(
        'from adsl import *\nscene = decal(Cube((0.4, 0.02, 0.3), center=(0, 0, 0.15)), picture("art"))\n'
    )
    out = tmp_path / "o"
    assert main(["run", str(program), "--out", str(out), "-q", "--picture", f"art={tmp_path / 'photo.png'}"]) == 0
    (texture,) = Scene.load(out / "scene.adsl").parts[0].textures
    assert texture.picture.shape == (30, 40, 4) and tuple(texture.picture[0, 0]) == (10, 200, 30, 255)
    assert main(["run", str(program), "--out", str(out), "-q", "--picture", "art"]) == 2
    assert "must be NAME=FILE" in capsys.readouterr().err
