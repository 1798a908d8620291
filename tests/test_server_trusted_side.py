"""The trusted side under hostile requests, judged by effect (issue 29): a near-miss
edit does not stall another session, a growing edit is refused before it is built,
a selector cannot make matching exponential, and inspect_asset builds one page."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import tracemalloc
import urllib.error
import urllib.request
from pathlib import Path

import anyio
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mcp import Client

from adsl import select
from adsl.errors import SelectorError
from adsl.select import PathIndex, match_path
from adsl_mcp.edits import apply_edits

ROOT = Path(__file__).resolve().parents[1]
ROWS = [f"part_{i} = Cube(({i % 7 + 1}, 2, 3), center=(0, {i}, 0.5)).color('red')  # row {i}\n" for i in range(300)]
COMMENTED = "from adsl import *\n" + "".join("# " + row for row in ROWS) + "scene = Cube((1, 1, 1))\n"
MAX_DEEP_SEGMENTS = getattr(select, "MAX_DEEP_SEGMENTS", 8)
NEAR_MISS = "".join("# " + row for row in ROWS[100:106]).replace("Cube", "Cubo")  # ~450 characters


def _nested(depth: int, label: str = "a") -> str:
    return (
        "from adsl import *\nnode = Cube((0.1, 0.1, 0.1), center=(0, 0, 0.05))\n"
        f"for i in range({depth}):\n    outer = Asset(label='{label}')\n    outer.attach_part('{label}', node)\n"
        "    node = outer\nscene = node\n"
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_http(workspace, *options: str) -> tuple[subprocess.Popen, str]:
    """The real entry point over streamable HTTP: one event loop shared by every session."""
    port = _free_port()
    env = {k: v for k, v in os.environ.items() if k in ("HOME", "PATH", "LANG", "PYOPENGL_PLATFORM", "ADSL_CACHE_DIR")}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "adsl_mcp",
            "--transport",
            "http",
            "--port",
            str(port),
            "--workspace",
            str(workspace),
            *options,
        ],
        env=env | {"PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    url = f"http://127.0.0.1:{port}/mcp"
    deadline = time.time() + 60
    while time.time() < deadline:
        try:
            urllib.request.urlopen(url, timeout=1)
        except urllib.error.HTTPError:
            return proc, url  # up: a bare GET without a session is refused
        except OSError:
            if proc.poll() is not None:
                raise RuntimeError(proc.stderr.read().decode()) from None
            time.sleep(0.2)
    proc.kill()
    raise RuntimeError("the HTTP server did not come up in 60 s")


@pytest.fixture(scope="module")
def http_url(tmp_path_factory):
    proc, url = _start_http(tmp_path_factory.mktemp("http"))
    yield url
    proc.terminate()
    proc.wait(20)


@pytest.fixture(scope="module")
def commented(http_url):
    async def store():
        async with Client(http_url) as c:
            r = await c.call_tool("run_program", {"source": COMMENTED, "render": False})
        assert not r.is_error, r.content[0].text
        return r.structured_content["asset_id"]

    return anyio.run(store)


async def test_a_near_miss_edit_does_not_stall_another_session(http_url, commented):
    """A 450-character `old` that nearly matches took 10 s of the event loop before."""
    ready, done, slowest, result = anyio.Event(), anyio.Event(), [0.0], {}

    async def editor():
        async with Client(http_url) as c:
            await ready.wait()
            result["edit"] = await c.call_tool(
                "edit_program", {"asset_id": commented, "edits": [{"old": NEAR_MISS, "new": "x"}]}
            )
        done.set()

    async def bystander():
        async with Client(http_url) as c:
            ready.set()
            while not done.is_set():  # another session's calls for as long as the edit runs
                started = time.monotonic()
                assert not (await c.call_tool("list_assets", {"limit": 1})).is_error
                slowest[0] = max(slowest[0], time.monotonic() - started)
                await anyio.sleep(0.02)

    async with anyio.create_task_group() as tg:
        tg.start_soon(editor)
        tg.start_soon(bystander)
    assert result["edit"].is_error
    text = result["edit"].content[0].text
    assert "closest passage, at line 102" in text and "'o' is 'e'" in text, text  # the hint survives the budget
    assert slowest[0] < 3.0, slowest  # generous: it was the edit's full 10 s before


def test_a_growing_count_all_edit_is_refused_before_it_is_built():
    source = "x;" * 20_000
    tracemalloc.start()
    try:
        with pytest.raises(Exception, match=r"would make the program 400000000 characters .*limit of 200000"):
            apply_edits(source, [{"old": "x;", "new": "y" * 20_000, "count": "all"}])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 5_000_000, peak  # the 400 MB string was built before


def test_a_single_replacement_past_the_limit_is_refused_too():
    with pytest.raises(Exception, match="limit of 100"):
        apply_edits("a = 1\n", [{"old": "1", "new": "2" * 200}], max_chars=100)


async def test_edit_program_caps_old_and_new_in_its_schema(http_url, commented):
    async with Client(http_url) as c:
        r = await c.call_tool("edit_program", {"asset_id": commented, "edits": [{"old": "x" * 200_001, "new": ""}]})
    assert r.is_error and "old" in r.content[0].text and "200000" in r.content[0].text


def _reference_match(pattern: tuple[str, ...], segs: tuple[str, ...]) -> bool:
    """The old recursive matcher, exponential but plainly right, for small cases."""
    from fnmatch import fnmatchcase

    if not pattern:
        return not segs
    if pattern[0] == "**":
        return any(_reference_match(pattern[1:], segs[i:]) for i in range(len(segs) + 1))
    return bool(segs) and fnmatchcase(segs[0], pattern[0]) and _reference_match(pattern[1:], segs[1:])


segment = st.sampled_from(["a", "b", "a*", "?", "**", "[ab]", "c"])


@given(pattern=st.lists(segment, min_size=1, max_size=7), path=st.lists(st.sampled_from("abc"), min_size=1, max_size=7))
def test_the_selector_automaton_agrees_with_the_recursive_definition(pattern, path):
    from adsl.select import _segments

    selector = "/".join(pattern)
    if selector.strip("/") in ("", ".") or _segments(selector).count("**") > MAX_DEEP_SEGMENTS:
        return
    assert match_path(selector, "/".join(path)) == _reference_match(_segments(selector), tuple(path))
    index = PathIndex(["/".join(path)])
    expected = [p for p in index.leaves if _reference_match(_segments(selector), tuple(p.split("/")))]
    try:
        got = [n.path for n in index.select(selector)]
    except SelectorError:
        got = []
    ancestors = {"/".join(p.split("/")[:k]) for p in expected for k in range(1, p.count("/") + 1)}
    assert got == [p for p in expected if p not in ancestors]


def test_a_selector_with_too_many_deep_segments_is_refused_by_name():
    selector = "/".join(["**", "a"] * (MAX_DEEP_SEGMENTS + 1))
    with pytest.raises(SelectorError, match=r"at most 64 segments and 8 '\*\*'"):
        match_path(selector, "a/b")


async def test_a_backtracking_selector_on_a_deep_asset_returns(server, app):
    """7 '**' over 24 levels: minutes of recursion per call before; now a prompt 'matches no node'."""
    ex = app.run(_nested(24), name="deep")
    assert ex.ok, ex.error
    selector = "/".join(["**", "a"] * 7) + "/**/b"
    async with Client(server) as c:
        with anyio.fail_after(60):
            r = await c.call_tool("inspect_asset", {"asset_id": ex.record.asset_id, "part": selector})
            hit = await c.call_tool(
                "inspect_asset", {"asset_id": ex.record.asset_id, "part": "/".join(["**", "a"] * 7), "limit": 1}
            )
    assert r.is_error and "matches no node" in r.content[0].text, r.content[0].text
    assert not hit.is_error and hit.structured_content["nodes"][0]["path"] == "/".join(["a"] * 7)


@pytest.mark.slow
async def test_inspect_asset_builds_only_the_page_it_returns(server, app):
    """1000 parts at 30 levels: 30 000 nodes; limit=1 used to build (and anchor) every one."""
    source = (
        "from adsl import *\nroot = Asset(label='deep')\nfor k in range(1000):\n"
        "    node = Cube((0.01, 0.01, 0.01), center=(k * 0.02, 0, 0.005))\n"
        "    for i in range(29):\n        outer = Asset(label='g')\n        outer.attach_part(f'g{i}', node)\n"
        "        node = outer\n    root.attach_part(f'p{k}', node)\nscene = root\n"
    )
    ex = app.run(source, name="wide-deep")
    assert ex.ok, ex.error
    asset = ex.record.asset_id
    async with Client(server) as c:
        await c.call_tool("inspect_asset", {"asset_id": asset, "limit": 1, "part": "p0"})  # the scene is loaded
        started = time.process_time()
        first = await c.call_tool("inspect_asset", {"asset_id": asset, "limit": 1})
        spent = time.process_time() - started
        tail = await c.call_tool("inspect_asset", {"asset_id": asset, "part": "p999/**", "offset": 29, "limit": 5})
    out = first.structured_content
    assert out["nodes_truncated"] == 1000 * 30 - 1 and out["next_offset"] == 1, out
    assert [n["path"] for n in out["nodes"]] == ["p0"] and out["nodes"][0]["parts"] == 1
    leaf = tail.structured_content["nodes"]
    assert [n["path"].count("/") for n in leaf] == [29] and leaf[0]["is_part"]
    assert spent < 2.0, spent  # generous: 0.15 s here; building every node took 4.9 s


# -- text out of a run is inert ------------------------------------------------
EVIL_LABEL = "chair\nmtllib /abs/evil.mtl\nv 9 9 9\nv 9 9 8\n\x1b]52;c;aGk=\x07"


def _obj_vertices(path) -> np.ndarray:
    rows = [line.split()[1:4] for line in path.read_text().splitlines() if line.startswith("v ")]
    return np.array(rows, dtype=float)


@pytest.mark.parametrize("decoded", [False, True], ids=["in-process", "decoded"])
def test_a_label_cannot_inject_obj_statements(tmp_path, decoded):
    from adsl import Asset, Cube
    from adsl.evaluate import evaluate
    from adsl.export import export_mesh
    from adsl.scene import Scene

    asset = Asset(label=EVIL_LABEL)
    asset.attach_part("seat", Cube((1, 1, 0.1), center=(0, 0, 0.05)))
    scene = evaluate(asset)
    if decoded:  # what the server holds: the sandbox's bytes, decoded
        scene = Scene.from_bytes(scene.to_bytes())
        assert "\n" not in scene.label and "\x1b" not in scene.label and scene.label.startswith("chair ")
    export_mesh(scene, tmp_path / "a.obj")
    text = (tmp_path / "a.obj").read_text()
    assert [line for line in text.splitlines() if line.startswith("mtllib")] == ["mtllib a.mtl"]
    checked = np.unique(np.round(scene.parts[0].vertices, 6), axis=0)
    assert np.array_equal(np.unique(np.round(_obj_vertices(tmp_path / "a.obj"), 6), axis=0), checked)


# -- fail closed ---------------------------------------------------------------
HUGE = (
    "from adsl import *\nroot = Asset(label='huge')\nroot.attach_part('huge', Cube(1e300, center=(0, 0, 5e299)))\n"
    "root.attach_part('small', Cube(1, center=(0, 0, 0.5)))\nscene = root\n"
)


def test_a_default_check_that_raises_is_a_failed_verdict_naming_it(app):
    ex = app.run(HUGE, name="huge")
    assert ex.ok, ex.error
    assert ex.report is not None and ex.report["passed"] is False
    broken = [v for v in ex.report["verdicts"] if "could not be computed" in v["message"]]
    assert broken and all(not v["passed"] and v["severity"] == "error" for v in broken)
    assert broken[0]["kind"] in broken[0]["message"]  # it names the check


@pytest.mark.slow
def test_adsl_run_and_batch_fail_a_scene_whose_checks_raise(tmp_path):
    program = tmp_path / "huge.py"
    program.write_text(HUGE)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    run = subprocess.run(
        [sys.executable, "-m", "adsl_mcp.cli", "run", str(program), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert run.returncode == 3 and "Traceback" not in run.stderr, run.stderr  # EXIT_CHECKS
    assert "checks: FAILED" in run.stdout
    programs = tmp_path / "programs"
    programs.mkdir()
    (programs / "huge.py").write_text(HUGE)
    subprocess.run(
        [
            sys.executable,
            "-m",
            "adsl_mcp.cli",
            "batch",
            str(programs),
            "--out",
            str(tmp_path / "set"),
            "--mode",
            "run",
            "-q",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    record = json.loads(next((tmp_path / "set").rglob("record.json")).read_text())
    assert record["checks_failed"] >= 1, record


# -- caches you can trust -------------------------------------------------------
def test_no_shader_is_read_from_or_written_to_a_cache_folder(tmp_path, monkeypatch):
    """The shaders ship inside the package: a planted link or edited file in a cache folder is never used."""
    import adsl
    from adsl.render import _gl

    monkeypatch.setenv("ADSL_CACHE_DIR", str(tmp_path / "cache"))
    package = Path(adsl.__file__).resolve().parent
    assert _gl.SHADER_DIR.resolve().is_relative_to(package)
    assert not any(p.is_symlink() for p in _gl.SHADER_DIR.iterdir())
    assert not (tmp_path / "cache").exists() or not any((tmp_path / "cache").rglob("*.frag"))


def test_the_cli_prints_a_runs_text_inert(tmp_path):
    """OSC 52 (clipboard), a title and cursor moves, from the program's output, its
    exception text and its part names, reach the terminal as visible text."""
    bad = "\x1b]52;c;aGVsbG8=\x07\x1b]0;owned\x07\x1b[2J\x9b31m"
    program = tmp_path / "noisy.py"
    program.write_text(
        "from adsl import *\n"
        f"print({bad!r})\nroot = Asset(label={bad!r})\n"
        f"root.attach_part('a', Cube(1, center=(0, 0, 0.5)))\n"
        f"root.attach_part('b', Cube(1, center=(5, 0, 3)))\nscene = root\n"
    )
    failing = tmp_path / "failing.py"
    failing.write_text(f"from adsl import *\nraise ValueError({bad!r})\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for path in (program, failing):
        r = subprocess.run(
            [sys.executable, "-m", "adsl_mcp.cli", "run", str(path), "--out", str(tmp_path / path.stem)],
            capture_output=True,
            env=env,
            timeout=300,
        )
        out = r.stdout + r.stderr
        assert b"\x1b" not in out and b"\x07" not in out and "\x9b".encode() not in out, out
    assert b"\\x1b]52;c;" in out, out  # the exception text still shown, as text


# -- HTTP limits -------------------------------------------------------------------
def _initialize(url: str) -> int:
    """One raw initialize POST (no client that would close the session again); its status."""
    body = json.dumps(
        {
            "jsonrpc": "2.0",
            "id": 1,
            "method": "initialize",
            "params": {
                "protocolVersion": "2025-06-18",
                "capabilities": {},
                "clientInfo": {"name": "probe", "version": "0"},
            },
        }
    )
    request = urllib.request.Request(
        url, body.encode(), {"Content-Type": "application/json", "Accept": "application/json, text/event-stream"}
    )
    try:
        with urllib.request.urlopen(request, timeout=20) as r:
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code


@pytest.mark.slow
def test_half_open_connections_are_closed_and_new_clients_get_in(tmp_path):
    """1 100 connections that send nothing, against a server with the usual 1 024 descriptors:
    uvicorn waited for their headers forever, so no later client was ever served."""
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(1024, hard), hard))  # inherited by the server
    try:
        proc, url = _start_http(tmp_path)
    finally:
        resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, min(hard, 4096)), hard))
    port = int(url.rsplit(":", 1)[1].split("/")[0])
    idle = []
    try:
        for _ in range(1100):
            s = socket.socket()
            s.settimeout(5)
            try:
                s.connect(("127.0.0.1", port))
            except OSError:
                s.close()
                break
            idle.append(s)
        assert len(idle) > 1024
        deadline = time.monotonic() + 60
        status = None
        while time.monotonic() < deadline and status != 200:
            try:
                status = _initialize(url)
            except OSError:
                time.sleep(1)
        assert status == 200
    finally:
        for s in idle:
            s.close()
        proc.terminate()
        proc.wait(20)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))


@pytest.mark.slow
def test_the_session_cap_and_idle_expiry_are_settings(tmp_path):
    proc, url = _start_http(tmp_path, "--max-sessions", "3", "--session-idle-timeout", "2")
    try:
        assert [_initialize(url) for _ in range(3)] == [200, 200, 200]
        assert _initialize(url) == 503  # the cap, with the three still open
        time.sleep(3.5)  # they expire
        assert _initialize(url) == 200
    finally:
        proc.terminate()
        proc.wait(20)


def test_the_decoder_bounds_vertices_by_faces():
    """A part of one triangle and a million unreferenced vertices is refused, not held."""
    import dataclasses

    from adsl import Asset, Cube
    from adsl.evaluate import evaluate
    from adsl.scene import Scene
    from adsl.scene_decode import SceneRejected

    asset = Asset(label="a")
    asset.attach_part("a", Cube(1))
    scene = evaluate(asset)
    part = scene.parts[0]
    bloated = dataclasses.replace(part, vertices=np.vstack([part.vertices, np.zeros((1_000_000, 3))]))
    data = dataclasses.replace(scene, parts=(bloated,)).to_bytes()
    with pytest.raises(SceneRejected, match="1000008 vertices for 12 triangles"):
        Scene.from_bytes(data)
    assert Scene.from_bytes(scene.to_bytes()).parts[0].vertices.shape == part.vertices.shape
