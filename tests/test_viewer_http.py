"""The viewer routes of the real ``adsl-mcp --transport http`` server answer
exactly the Host and Origin headers that its ``/mcp`` endpoint answers, so a
web page cannot read a stored asset by DNS rebinding."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from adsl.scene import ROOT_LINK, Part, Scene
from adsl_mcp.store import Store

# slow: the viewer server in a subprocess
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
ALLOWED = "viewer.test"  # a name an operator exposes with --allowed-host


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _status(port: int, path: str, **headers: str) -> int:
    """HTTP status of a GET to the server on ``port`` with these headers (``Host`` among them)."""
    request = urllib.request.Request(f"http://127.0.0.1:{port}{path}", headers=headers)
    try:
        with urllib.request.urlopen(request, timeout=10) as response:
            return response.status
    except urllib.error.HTTPError as exc:
        return exc.code


def _box_scene() -> Scene:
    import trimesh

    box = trimesh.creation.box(extents=(0.2, 0.3, 0.4))
    return Scene("box", (Part("box", ROOT_LINK, box.vertices, box.faces),))


@pytest.fixture(scope="module", params=["loopback default", "with --allowed-host"])
def served(request, tmp_path_factory):
    """A stored asset, and the HTTP server over its workspace: (port, asset_id, extra allowed Host or None)."""
    workspace = tmp_path_factory.mktemp("ws")
    asset = Store(workspace).add_version("# box", name="box", files={"scene.adsl": _box_scene().to_bytes()}).asset_id
    port = _free_port()
    extra = f"{ALLOWED}:{port}" if request.param == "with --allowed-host" else None
    args = [sys.executable, "-m", "adsl_mcp", "--transport", "http", "--port", str(port), "--workspace", str(workspace)]
    args += ["--allowed-host", extra] if extra else []
    env = {k: v for k, v in os.environ.items() if k in ("HOME", "PATH", "LANG", "PYOPENGL_PLATFORM")}
    proc = subprocess.Popen(
        args, env=env | {"PYTHONPATH": str(ROOT)}, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    deadline = time.time() + 60
    while _status_or_none(port, "/view/_static/main.js") != 200:
        if proc.poll() is not None:
            raise RuntimeError(proc.stderr.read().decode())
        if time.time() > deadline:
            proc.kill()
            raise RuntimeError(f"adsl-mcp did not serve /view on port {port} within 60 s")
        time.sleep(0.2)
    yield port, asset, extra
    proc.terminate()
    proc.wait(20)
    proc.stderr.close()


def _status_or_none(port: int, path: str) -> int | None:
    try:
        return _status(port, path, Host=f"127.0.0.1:{port}")
    except OSError:  # not listening yet
        return None


def _viewer_paths(asset: str) -> list[str]:
    return [
        f"/view/{asset}/",
        f"/view/{asset}",
        f"/view/{asset}/manifest.json",
        f"/view/{asset}/asset.glb",
        "/view/_static/viewer.js",
    ]


def test_viewer_answers_the_hosts_mcp_answers(served):
    port, asset, extra = served
    good = [f"127.0.0.1:{port}", f"localhost:{port}"] + ([extra] if extra else [])
    foreign = [f"evil.example:{port}", "evil.example", f"{ALLOWED}:{port}" if not extra else f"{ALLOWED}:{port + 1}"]
    for host in good:
        for path in _viewer_paths(asset):
            assert _status(port, path, Host=host) in (200, 307), (host, path)
        assert _status(port, "/mcp", Host=host) != 421, host  # /mcp accepts it too (and wants a session)
    for host in foreign:
        assert _status(port, "/mcp", Host=host) == 421, host
        for path in _viewer_paths(asset) + ["/view/nope/manifest.json"]:
            assert _status(port, path, Host=host) == 421, (host, path)


def test_viewer_refuses_pages_of_other_origins(served):
    port, asset, extra = served
    host = extra or f"127.0.0.1:{port}"
    manifest = f"/view/{asset}/manifest.json"
    assert _status(port, manifest, Host=host, Origin=f"http://{host}") == 200
    assert _status(port, "/mcp", Host=host, Origin="http://evil.example") == 403
    assert _status(port, manifest, Host=host, Origin="http://evil.example") == 403
    assert _status(port, f"/view/{asset}/asset.glb", Host=host, Origin=f"http://evil.example:{port}") == 403
