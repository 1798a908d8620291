"""Hostile *scenes*: what a program returns is checked before trusted code
(coal, manifold3d, the renderer, the store) sees it. Judged by effect: a
clear error naming the field, and the next run still works."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest
from sandbox_helpers import BENIGN, REAL_OS, require_layers

from adsl.scene import Part, Scene
from adsl.scene_decode import MAX_LABEL, MAX_PATH_DEPTH, SceneRejected, loads_bounded
from adsl_mcp.sandbox import Sandbox, SandboxConfig, protocol

# slow: hostile programs against a live sandbox
pytestmark = pytest.mark.slow

TETRA = "[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]"


def _forged_part(faces: str) -> str:
    return (
        "import numpy as np\nfrom adsl.scene import Part, Scene\n"
        f"v = np.array({TETRA}, dtype=float)\n"
        f"f = np.array({faces})\n"
        "scene = Scene('forged', (Part('blob', 'base', v, f),))\n"
    )


@pytest.fixture(scope="module")
def sandbox():
    with Sandbox(SandboxConfig(timeout=5, workers=1)) as sb:
        require_layers(sb)
        yield sb


def run_then_benign(sandbox, source: str):
    result = sandbox.run(source)
    after = sandbox.run(BENIGN)
    assert after.ok, after.error
    return result


# -- through the sandbox -------------------------------------------------------


def test_negative_face_indices_are_refused(sandbox):
    # numpy wraps -1 to the last vertex, so a numpy-side check would pass it;
    # coal reads it as an index near 4e9 and the server used to die with SIGSEGV.
    r = run_then_benign(sandbox, _forged_part("[[0, 2, 1], [0, -1, 2], [0, 1, -4000000], [1, 2, 3]]"))
    assert not r.ok and r.scene is None
    assert r.error.type == "InvalidScene"
    assert "face indices from -4000000 to 3" in r.error.message and "'blob'" in r.error.message


def test_face_index_past_the_vertices_is_refused(sandbox):
    r = run_then_benign(sandbox, _forged_part("[[0, 2, 1], [0, 3, 2], [0, 1, 3], [1, 2, 99]]"))
    assert r.error.type == "InvalidScene" and "only vertices 0 to 3 exist" in r.error.message


def test_over_long_label_is_refused(sandbox):
    src = "from adsl import *\na = Asset('L' * 40_000)\na.attach_part('x', cube((1, 1, 1)))\nscene = a\n"
    r = run_then_benign(sandbox, src)
    assert r.error.type == "InvalidScene"
    assert f"longer than the {MAX_LABEL} characters allowed" in r.error.message
    assert len(r.error.message) < 400  # the label itself is not echoed back whole


def test_deeply_nested_paths_are_refused(sandbox):
    src = (
        "from adsl import *\nroot = Asset('root')\nnode = root\n"
        "for i in range(400):\n    child = Asset(f'n{i}')\n    node.attach_part(f'n{i}', child)\n    node = child\n"
        "node.attach_part('leaf', cube((1, 1, 1)))\nscene = root\n"
    )
    r = run_then_benign(sandbox, src)
    assert not r.ok and r.error.type in ("InvalidScene", "RecursionError"), r.error
    if r.error.type == "InvalidScene":
        assert f"at most {MAX_PATH_DEPTH} are allowed" in r.error.message


def test_deeply_nested_forged_frame_is_a_clean_error(sandbox):
    body = b"[" * 100_000 + b"]" * 100_000
    frame = protocol._HEAD.pack(protocol.MAGIC, len(body), 0) + body
    src = (
        REAL_OS
        + f"frame = {frame!r}\n"
        + "for fd in range(3, 12):\n    try:\n        os.write(fd, frame)\n    except OSError:\n        pass\n"
        + "os._exit(0)\n"
    )
    r = run_then_benign(sandbox, src)  # Sandbox.run returns, never raises
    assert not r.ok and r.scene is None
    assert r.error.type in ("SandboxError", "Crash"), r.error


def test_a_refused_scene_is_stored_as_the_programs_failure(tmp_path):
    """Through the App: the forged scene becomes a failed version with a clear
    error, no default check runs on it, and the next program still runs."""
    from adsl_mcp.app import App
    from adsl_mcp.config import ServerConfig

    app = App(ServerConfig(workspace=tmp_path, workers=1))
    try:
        bad = app.run(_forged_part("[[0, 2, 1], [0, -1, 2], [0, 1, -3], [1, 2, 3]]"))
        assert bad.error is not None and bad.error.type == "InvalidScene"
        assert bad.record.status == "failed"
        good = app.run(BENIGN)
        assert good.ok and good.report is not None
    finally:
        app.close()


# -- the decoder alone (no sandbox) ----------------------------------------------


def _scene_bytes(**edit) -> bytes:
    v = np.array(json.loads(TETRA), dtype=float)
    scene = Scene("s", (Part("blob", "base", v, np.array([[0, 2, 1], [0, 3, 2], [0, 1, 3], [1, 2, 3]])),))
    data = scene.to_bytes()
    if not edit:
        return data
    src = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for name in src.namelist():
            raw = src.read(name)
            if name == "scene.json":
                header = json.loads(raw)
                for key, value in edit.items():
                    if key.startswith("part_"):
                        header["parts"][0][key[5:]] = value
                    else:
                        header[key] = value
                raw = json.dumps(header)
            z.writestr(name, raw)
    return out.getvalue()


def test_the_decoder_round_trips_a_valid_scene():
    scene = Scene.from_bytes(_scene_bytes())
    assert scene.parts[0].faces.tolist() == [[0, 2, 1], [0, 3, 2], [0, 1, 3], [1, 2, 3]]


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        ({"label": "x" * 5000}, "the scene label 'xxxx"),
        ({"part_path": "a/" * 100 + "b"}, "101 levels deep"),
        ({"part_color": [1, 2]}, "color has shape (2,)"),
        ({"part_bounds": [[0, 0, 0], [1, 1, float("nan")]]}, "NaN or infinite"),
        ({"part_alpha": "opaque"}, "alpha must be a number"),
        ({"part_link": "nowhere"}, "which the scene does not define"),
        ({"labels": {"a": "y" * 1000}}, "labels['a']"),
        (
            {
                "joints": [
                    {
                        "name": "j",
                        "joint_type": "warp",
                        "parent": "base",
                        "child": "base",
                        "origin": np.eye(4).tolist(),
                        "axis": [0, 0, 1],
                        "limit": None,
                    }
                ]
            },
            "joint_type 'warp'",
        ),
    ],
)
def test_the_decoder_names_the_bad_field(edit, words):
    with pytest.raises(SceneRejected, match=None) as info:
        Scene.from_bytes(_scene_bytes(**edit))
    assert words in str(info.value)


def test_counts_are_checked_before_arrays_are_read():
    with pytest.raises(SceneRejected, match="4 triangles, more than the limit of 3"):
        Scene.from_bytes(_scene_bytes(), max_triangles=3)
    with pytest.raises(SceneRejected, match="1 parts, more than the limit of 0"):
        Scene.from_bytes(_scene_bytes(), max_parts=0)


def test_nested_json_is_refused_before_parsing():
    with pytest.raises(SceneRejected, match="nests 200000 levels deep"):
        loads_bounded(b"[" * 200_000 + b"]" * 200_000, max_depth=8)
    # Brackets inside strings do not count.
    assert loads_bounded(json.dumps({"a": "[[[[[[[[[[[[[[[["}), max_depth=1) == {"a": "[[[[[[[[[[[[[[[["}
    with pytest.raises(protocol.BadResult, match="levels deep"):
        body = b'{"error": ' * 50 + b"1" + b"}" * 50
        protocol.decode_result(protocol._HEAD.pack(protocol.MAGIC, len(body), 0) + body, 1000)
