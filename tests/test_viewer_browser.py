"""The viewer page in a real headless Chromium (driven by playwright-core).

Each test serves a laptop (a base and a hinged lid) and checks what a person
would: the canvas draws the asset, the lid slider moves the lid exactly as
``Scene.posed`` does, picking and the part tree select parts, the colour mode
and version picker work, and the MCP App works inside a host iframe.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from external_tools import missing_tool

from adsl.scene import Scene

# slow: headless Chromium: 18-50 s a test
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
DRIVER = ROOT / "tests" / "viewer_driver.mjs"
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
BACKGROUND = np.array([0xF3, 0xF4, 0xF6])


def _missing_tools() -> list[str]:
    missing = []
    if not Path(CHROMIUM).exists():
        missing.append(f"Chromium at {CHROMIUM} (apt-get install chromium, or set $CHROMIUM)")
    if not shutil.which("node"):
        missing.append("node on PATH (apt-get install nodejs npm)")
    if not (ROOT / "node_modules" / "playwright-core").is_dir():
        missing.append(f"{ROOT / 'node_modules' / 'playwright-core'} (npm ci)")
    return missing


@pytest.fixture(scope="module", autouse=True)
def _browser_tools():
    missing = _missing_tools()
    if missing:
        missing_tool("the browser tests need " + "; ".join(missing))


# -- the asset ---------------------------------------------------------------
def laptop_source(opening: float = 1.9, keyboard: bool = True) -> str:
    """An aDSL laptop: the lid hinges on the back edge of the base (axis -x, so
    a positive angle opens it) and starts ``opening`` radians open."""
    keys = (
        (
            'laptop.attach_part("keyboard", cube((0.26, 0.1, 0.002), center=(0, -0.02, 0.021), '
            "color=(0.08, 0.08, 0.09)))\n"
        )
        if keyboard
        else ""
    )
    return (
        "from adsl import *\n"
        'laptop = Asset(label="Laptop")\n'
        'laptop.attach_part("base", cube((0.32, 0.22, 0.02), center=(0, 0, 0.01), color=(0.28, 0.29, 0.33)))\n'
        f"{keys}"
        'lid = Asset(label="Lid")\n'
        'lid.attach_part("shell", cube((0.32, 0.22, 0.01), center=(0, 0, 0.025), color=(0.62, 0.64, 0.68)))\n'
        'lid.attach_part("screen", cube((0.28, 0.18, 0.0005), center=(0, 0.005, 0.01975), color=(0.1, 0.25, 0.6)))\n'
        'laptop.attach_part("lid", lid)\n'
        f'laptop.revolute("lid", axis="-x", origin=(0, 0.11, 0.02), limit=(0.0, 2.0), initial={opening})\n'
        "scene = laptop\n"
    )


def laptop(opening: float = 1.9, keyboard: bool = True) -> Scene:
    """The same program evaluated in this process (trusted test code)."""
    from adsl.evaluate import evaluate

    namespace: dict = {}
    exec(compile(laptop_source(opening, keyboard), "laptop.py", "exec"), namespace)
    return evaluate(namespace["scene"])


# -- helpers -----------------------------------------------------------------
def drive(plan: dict, tmp_path: Path) -> dict:
    plan_file = tmp_path / f"plan-{len(list(tmp_path.glob('plan-*')))}.json"
    plan_file.write_text(json.dumps(plan))
    proc = subprocess.run(["node", str(DRIVER), str(plan_file)], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert not out["errors"], out["errors"]
    return out


def image(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(Path(path).read_bytes())).convert("RGB")).astype(int)


def drawn_fraction(img: np.ndarray) -> float:
    """Share of pixels that are neither background nor a grey grid line."""
    differs = np.abs(img - BACKGROUND).sum(axis=2) > 40
    grey = (img.max(axis=2) - img.min(axis=2)) < 12
    return float((differs & ~grey).mean() + (differs & grey & (img.mean(axis=2) < 120)).mean())


READY = {"op": "wait", "expr": "window.adslViewer && window.adslViewer.ready"}


class Served:
    """``adsl view`` running in a subprocess; ``url`` is the page it printed."""

    def __init__(self, *args: str):
        env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
        env.pop("DISPLAY", None)
        self.log = tempfile.TemporaryFile("w+")  # a file, not a pipe: nothing can block on it
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "adsl_mcp.cli", "view", *args, "--no-browser"],
            stdout=subprocess.PIPE,
            stderr=self.log,
            text=True,
            env=env,
            cwd=ROOT,
        )
        line = self.proc.stdout.readline()
        if "http://" not in line:
            self.close()
            self.log.seek(0)
            raise AssertionError(f"adsl view printed {line!r}; stderr: {self.log.read()}")
        self.url = line.split()[-1]

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)
        self.proc.stdout.close()


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """`adsl view laptop.py`: the program runs in the sandbox (its OS layers
    off, as this trusted test program may run where they cannot be set up)."""
    path = tmp_path_factory.mktemp("viewer") / "laptop.py"
    path.write_text(laptop_source())
    server = Served(str(path), "--unsafe-no-sandbox")
    yield server
    server.close()


# -- tests -------------------------------------------------------------------
def test_lid_slider_poses_the_lid_as_the_dsl_does(served, tmp_path):
    scene = laptop()
    targets = [0.0, 0.45, 1.2, 2.0, 3.0]  # 3.0 is past the limit and must clamp to 2.0
    out = drive(
        {
            "url": served.url,
            "steps": [
                READY,
                {"op": "screenshot", "selector": "#viewer-canvas", "path": str(tmp_path / "rest.png")},
                {"op": "eval", "name": "rest_box", "expr": "adslViewer.partBox('lid/shell')"},
                {
                    "op": "eval",
                    "name": "sliders",
                    "expr": "[...document.querySelectorAll('input[type=range]')].map(s => [s.dataset.joint, +s.min, +s.max])",
                },
                {"op": "input", "selector": "input[data-joint=lid]", "value": 0.1},
                {"op": "frame"},
                {"op": "screenshot", "selector": "#viewer-canvas", "path": str(tmp_path / "closed.png")},
                {"op": "eval", "name": "slider_q", "expr": "adslViewer.joints.lid"},
                {"op": "eval", "name": "slider_box", "expr": "adslViewer.partBox('lid/shell')"},
                {
                    "op": "eval",
                    "name": "poses",
                    "expr": f"{json.dumps(targets)}.map(v => [adslViewer.setJoint('lid', v), adslViewer.partBox('lid/shell'), adslViewer.partBox('lid')])",
                },
                {"op": "eval", "name": "base_box", "expr": "adslViewer.partBox('base')"},
                {"op": "eval", "name": "up", "expr": "adslViewer.viewer.camera.up.toArray()"},
                {
                    "op": "eval",
                    "name": "z_on_screen",
                    "expr": "(() => { const v = adslViewer.viewer; const T = v.camera.position.constructor; const a = new T(0, 0, 0).project(v.camera), b = new T(0, 0, 0.2).project(v.camera); return [a.y, b.y]; })()",
                },
            ],
        },
        tmp_path,
    )

    rest, closed = image(tmp_path / "rest.png"), image(tmp_path / "closed.png")
    assert drawn_fraction(rest) > 0.03, "the canvas shows (almost) only background"
    changed = (np.abs(rest - closed).sum(axis=2) > 30).mean()
    assert changed > 0.01, f"moving the lid slider changed only {changed:.2%} of the picture"

    assert out["sliders"] == [["lid", 0.0, 2.0]]
    np.testing.assert_allclose(out["rest_box"], scene.part("lid/shell").bounds, atol=1e-6)
    q = out["slider_q"]
    assert abs(q - 0.1) < 0.003  # the slider's step snaps the value
    np.testing.assert_allclose(out["slider_box"], scene.posed({"lid": q}).part("lid/shell").bounds, atol=1e-5)
    for v, (q, shell, lid) in zip(targets, out["poses"], strict=False):
        assert q == pytest.approx(min(v, 2.0))
        posed = scene.posed({"lid": q})
        np.testing.assert_allclose(shell, posed.part("lid/shell").bounds, atol=1e-5)
        union = np.stack([posed.part("lid/shell").bounds, posed.part("lid/screen").bounds])
        np.testing.assert_allclose(lid, [union[:, 0].min(0), union[:, 1].max(0)], atol=1e-5)
    np.testing.assert_allclose(out["base_box"], scene.part("base").bounds, atol=1e-9)
    assert out["up"] == [0, 0, 1]
    low, high = out["z_on_screen"]
    assert high > low, "a point higher in z must be drawn higher on screen (Z-up)"


def test_picking_and_the_tree_select_parts(served, tmp_path):
    out = drive(
        {
            "url": served.url,
            "steps": [
                READY,
                {
                    "op": "eval",
                    "name": "tree",
                    "expr": "[...document.querySelectorAll('.tree .node')].map(n => n.dataset.path)",
                },
                {"op": "click", "selector": ".node[data-path='lid/screen']"},
                {"op": "eval", "name": "tree_selected", "expr": "adslViewer.selected"},
                {"op": "eval", "name": "info", "expr": "document.getElementById('selection-info').innerText"},
                {
                    "op": "eval",
                    "name": "tree_hover",
                    "expr": "(document.querySelector(\".node[data-path='lid']\").dispatchEvent(new MouseEvent('mouseenter')), [adslViewer.hovered, Object.fromEntries([...adslViewer.viewer.meshes].map(([p, m]) => [p, m.material.emissiveIntensity > 0]))])",
                },
            ],
        },
        tmp_path,
    )
    assert out["tree"] == ["base", "keyboard", "lid", "lid/shell", "lid/screen"]
    assert out["tree_selected"] == "lid/screen"
    assert "lid/screen" in out["info"] and "cube" in out["info"]
    hovered, lit = out["tree_hover"]
    assert hovered == "lid"  # hovering a tree node lights every part below it
    assert lit == {"base": False, "keyboard": False, "lid/shell": True, "lid/screen": True}
    # base box centre, nudged to the front face, which faces the camera
    picked = drive(
        {
            "url": served.url,
            "steps": [
                READY,
                {
                    "op": "eval",
                    "name": "front",
                    "expr": "(() => { const v = adslViewer.viewer; const T = v.camera.position.constructor; const p = new T(0.08, -0.11, 0.01).project(v.camera); const r = v.canvas.getBoundingClientRect(); return [r.left + (p.x + 1) / 2 * r.width, r.top + (1 - p.y) / 2 * r.height]; })()",
                },
            ],
        },
        tmp_path,
    )["front"]
    out = drive(
        {
            "url": served.url,
            "steps": [
                READY,
                {"op": "mouse", "x": picked[0], "y": picked[1], "move_only": True},
                {"op": "frame"},
                {"op": "eval", "name": "hovered", "expr": "adslViewer.hovered"},
                {"op": "mouse", "x": picked[0], "y": picked[1]},
                {"op": "frame"},
                {"op": "eval", "name": "selected", "expr": "adslViewer.selected"},
                {"op": "eval", "name": "info", "expr": "document.getElementById('selection-info').innerText"},
                {"op": "eval", "name": "highlighted", "expr": "document.querySelector('.node.selected').dataset.path"},
                {"op": "mouse", "x": 5, "y": 5},  # the side panel: selection stays
                {"op": "eval", "name": "still", "expr": "adslViewer.selected"},
            ],
        },
        tmp_path,
    )
    assert out["hovered"] == "base"
    assert out["selected"] == "base"
    assert out["highlighted"] == "base"
    assert "base" in out["info"]
    assert "0.3200 × 0.2200 × 0.0200" in out["info"]
    assert out["still"] == "base"


def test_part_colour_mode_recolours_the_picture(served, tmp_path):
    out = drive(
        {
            "url": served.url,
            "steps": [
                READY,
                {"op": "screenshot", "selector": "#viewer-canvas", "path": str(tmp_path / "shaded.png")},
                {"op": "click", "selector": "#mode-toggle"},
                {"op": "frame"},
                {"op": "eval", "name": "mode", "expr": "adslViewer.mode"},
                {
                    "op": "eval",
                    "name": "swatches",
                    "expr": "[...document.querySelectorAll('.tree .swatch')].map(s => s.style.background).filter(Boolean)",
                },
                {"op": "screenshot", "selector": "#viewer-canvas", "path": str(tmp_path / "parts.png")},
            ],
        },
        tmp_path,
    )
    assert out["mode"] == "parts"
    assert len(set(out["swatches"])) == 4, "every part gets its own colour"
    shaded, parts = image(tmp_path / "shaded.png"), image(tmp_path / "parts.png")
    assert (np.abs(shaded - parts).sum(axis=2) > 30).mean() > 0.02
    saturation = lambda img: (img.max(axis=2) - img.min(axis=2)).mean()  # noqa: E731
    assert saturation(parts) > saturation(shaded)


def test_version_picker_walks_the_store_history(tmp_path):
    from adsl_mcp.store import Store

    store = Store(tmp_path / "ws")
    v1 = store.add_version("# v1", name="laptop", files={"scene.adsl": laptop(0.3, keyboard=False).to_bytes()})
    store.add_version("# broken", asset_id=v1.asset_id, status="failed", error_type="SyntaxError", error_message="bad")
    store.add_version("# v3", asset_id=v1.asset_id, files={"scene.adsl": laptop(1.0).to_bytes()})
    server = Served(v1.asset_id, "--workspace", str(tmp_path / "ws"))
    try:
        out = drive(
            {
                "url": server.url,
                "steps": [
                    READY,
                    {
                        "op": "eval",
                        "name": "latest",
                        "expr": "[adslViewer.manifest.asset_version, adslViewer.paths.length]",
                    },
                    {
                        "op": "eval",
                        "name": "options",
                        "expr": "[...document.querySelectorAll('#version-select option')].map(o => [o.value, o.disabled])",
                    },
                    {
                        "op": "eval",
                        "name": "visible",
                        "expr": "getComputedStyle(document.querySelector('.versions')).display",
                    },
                    {
                        "op": "eval",
                        "name": "switched",
                        "expr": "(async () => { const s = document.getElementById('version-select'); s.value = '1'; s.dispatchEvent(new Event('change')); await new Promise(r => { const t = setInterval(() => { if (adslViewer.ready && adslViewer.manifest.asset_version === 1) { clearInterval(t); r(); } }, 20); }); return [adslViewer.manifest.asset_version, adslViewer.paths.length, adslViewer.joints.lid]; })()",
                    },
                ],
            },
            tmp_path,
        )
    finally:
        server.close()
    assert out["latest"] == [3, 4]
    assert out["options"] == [["1", False], ["2", True], ["3", False]]
    assert out["visible"] != "none"
    version, parts, q = out["switched"]
    assert (version, parts) == (1, 3)
    assert q == pytest.approx(1.0)  # the pose the user had is kept across versions


def _host_page(tmp_path: Path, result: dict, resources: dict[str, str]) -> str:
    """A minimal MCP Apps host: answers ui/initialize, sends the tool result,
    proxies resources/read from ``resources``."""
    from adsl_mcp.viewer.app_html import app_html

    (tmp_path / "app.html").write_text(app_html())
    (tmp_path / "host.html").write_text(
        "<!doctype html><html><body style='margin:0'>"
        "<iframe name='app' src='app.html' style='width:900px;height:600px;border:0'></iframe><script>"
        f"const RESULT = {json.dumps(result)}; const RESOURCES = {json.dumps(resources)};"
        """
        window.hostLog = [];
        const frame = document.querySelector('iframe');
        const send = (m) => frame.contentWindow.postMessage({jsonrpc: '2.0', ...m}, '*');
        window.addEventListener('message', (ev) => {
          const m = ev.data; window.hostLog.push(m.method || ('reply ' + m.id));
          if (m.method === 'ui/initialize') send({id: m.id, result: {protocolVersion: '2026-01-26',
              hostInfo: {name: 'test-host', version: '0'}, hostCapabilities: {serverResources: {}},
              hostContext: {containerDimensions: {height: 600}, theme: 'light',
                            styles: {variables: {'--color-background-primary': 'rgb(250, 240, 230)'}}}}});
          else if (m.method === 'ui/notifications/initialized') {
            send({method: 'ui/notifications/tool-input', params: {arguments: {}}});
            send({method: 'ui/notifications/tool-result', params: RESULT});
          } else if (m.method === 'resources/read') {
            const text = RESOURCES[m.params.uri];
            if (text === undefined) send({id: m.id, error: {code: -32602, message: 'no resource ' + m.params.uri}});
            else send({id: m.id, result: {contents: [{uri: m.params.uri, mimeType: 'application/json', text}]}});
          }
        });
        </script></body></html>"""
    )
    return (tmp_path / "host.html").as_uri()


def test_mcp_app_reads_the_asset_through_the_host(tmp_path):
    from adsl_mcp.viewer import viewer_manifest, viewer_resource_uri

    scene = laptop(0.8)
    versions = [{"version": 1, "status": "ok"}, {"version": 2, "status": "ok"}]
    resources = {
        viewer_resource_uri("laptop", 2): json.dumps(
            viewer_manifest(scene, asset_id="laptop", version=2, versions=versions)
        ),
        viewer_resource_uri("laptop", 1): json.dumps(
            viewer_manifest(laptop(0.2, keyboard=False), asset_id="laptop", version=1, versions=versions)
        ),
    }
    result = {
        "content": [{"type": "text", "text": "ran laptop v2"}],
        "structuredContent": {"asset_id": "laptop", "version": 2},
        "isError": False,
    }
    url = _host_page(tmp_path, result, resources)
    out = drive(
        {
            "url": url,
            "frame": "app",
            "viewport": [900, 600],
            "steps": [
                READY,
                {"op": "eval", "name": "shown", "expr": "[adslViewer.manifest.asset_version, adslViewer.paths.length]"},
                {"op": "eval", "name": "themed", "expr": "getComputedStyle(document.body).backgroundColor"},
                {
                    "op": "eval",
                    "name": "box",
                    "expr": "(adslViewer.setJoint('lid', 1.5), adslViewer.partBox('lid/shell'))",
                },
                {"op": "frame"},
                {"op": "screenshot", "path": str(tmp_path / "app.png")},
                {
                    "op": "eval",
                    "name": "other",
                    "expr": "(async () => { await adslViewer.loadVersion(1); return [adslViewer.manifest.asset_version, adslViewer.paths.length]; })()",
                },
                {"op": "eval", "name": "log", "expr": "window.parent.hostLog", "frame": None},
            ],
        },
        tmp_path,
    )
    assert out["shown"] == [2, 4]
    assert out["themed"] == "rgb(250, 240, 230)"  # the host's theme variables are applied
    np.testing.assert_allclose(out["box"], scene.posed({"lid": 1.5}).part("lid/shell").bounds, atol=1e-5)
    assert drawn_fraction(image(tmp_path / "app.png")) > 0.03
    assert out["other"] == [1, 3]
    log = out["log"]
    assert log[0] == "ui/initialize", log  # the View speaks first (SEP-1865 lifecycle)
    assert log.index("ui/notifications/initialized") < log.index("resources/read")


def test_mcp_app_shows_inline_manifests_and_errors(tmp_path):
    from adsl_mcp.viewer import viewer_manifest

    inline = {
        "content": [],
        "structuredContent": {"asset_id": "laptop"},
        "_meta": {"adsl/viewer": viewer_manifest(laptop(), asset_id="laptop", version=1)},
    }
    out = drive(
        {
            "url": _host_page(tmp_path, inline, {}),
            "frame": "app",
            "steps": [
                READY,
                {"op": "eval", "name": "paths", "expr": "adslViewer.paths"},
            ],
        },
        tmp_path,
    )
    assert out["paths"] == ["base", "keyboard", "lid/shell", "lid/screen"]

    failed = {"content": [{"type": "text", "text": "NameError: name 'cubee' is not defined (line 3)"}], "isError": True}
    out = drive(
        {
            "url": _host_page(tmp_path, failed, {}),
            "frame": "app",
            "steps": [
                {"op": "wait", "expr": "document.getElementById('status').classList.contains('error')"},
                {"op": "eval", "name": "status", "expr": "document.getElementById('status').textContent"},
            ],
        },
        tmp_path,
    )
    assert "cubee" in out["status"]


def test_exported_glb_keeps_its_joints_in_the_viewer(tmp_path):
    """`adsl view laptop.glb`: the page reads adsl/export's node extras and
    poses the lid like Scene.posed (a cross-check of the GLB's kinematics)."""
    from adsl.export import glb_bytes

    scene = laptop(1.3)
    (tmp_path / "laptop.glb").write_bytes(glb_bytes(scene))
    server = Served(str(tmp_path / "laptop.glb"))
    try:
        out = drive(
            {
                "url": server.url,
                "steps": [
                    READY,
                    {"op": "eval", "name": "paths", "expr": "[...adslViewer.paths].sort()"},
                    {
                        "op": "eval",
                        "name": "joint",
                        "expr": "[adslViewer.manifest.joints[0].name, adslViewer.manifest.joints[0].range, adslViewer.joints.lid]",
                    },
                    {
                        "op": "eval",
                        "name": "poses",
                        "expr": "[0, 0.7, 2.0].map(v => (adslViewer.setJoint('lid', v), Object.fromEntries(adslViewer.paths.map(p => [p, adslViewer.partBox(p)]))))",
                    },
                    {
                        "op": "eval",
                        "name": "download",
                        "expr": "document.querySelector('a.download').getAttribute('href')",
                    },
                ],
            },
            tmp_path,
        )
    finally:
        server.close()
    assert out["paths"] == sorted(scene.paths)
    assert out["joint"] == ["lid", [0.0, 2.0], pytest.approx(1.3)]
    for v, boxes in zip([0, 0.7, 2.0], out["poses"], strict=False):
        posed = scene.posed({"lid": v})
        for path, box in boxes.items():
            np.testing.assert_allclose(box, posed.part(path).bounds, atol=1e-5, err_msg=f"{path} at {v}")
    assert out["download"].endswith("/view/laptop/asset.glb")


def test_pictures_and_metals_show_in_the_viewer(tmp_path):
    """A decal's colours appear on the canvas, from the served manifest and from the
    exported GLB alike, and a chrome ball reflects the room (not one flat grey)."""
    from adsl.export import glb_bytes

    program = tmp_path / "shop.py"
    program.write_text(
        "from adsl import *\n"
        "import numpy as np\n"
        "img = np.zeros((32, 64, 3)); img[:, :32] = (0.95, 0.05, 0.05); img[:, 32:] = (0.05, 0.85, 0.1)\n"
        "board = decal(Cube((0.3, 0.02, 0.2), center=(-0.2, 0, 0.1), color=(0.9, 0.9, 0.9)), img)\n"
        'ball = Sphere(radius=0.08, center=(0.2, 0, 0.08), material="chrome")\n'
        'pane = Cube((0.2, 0.01, 0.2), center=(0.5, 0, 0.1), material="glass")\n'
        'scene = Asset("shop")\nscene.attach_part("board", board)\nscene.attach_part("ball", ball)\n'
        'scene.attach_part("pane", pane)\n'
    )
    namespace: dict = {}
    exec(compile(program.read_text(), "shop.py", "exec"), namespace)
    (tmp_path / "shop.glb").write_bytes(glb_bytes(namespace["scene"]))
    ball = (
        "(() => { const v = adslViewer.viewer; const T = v.camera.position.constructor; "
        "const r = v.canvas.getBoundingClientRect(); const c = new T(0.2, 0, 0.08).project(v.camera); "
        "const e = new T(0.2, 0, 0.16).project(v.camera); "
        "return [(c.x + 1) / 2 * r.width, (1 - c.y) / 2 * r.height, Math.abs(e.y - c.y) / 2 * r.height]; })()"
    )
    for source, args in (("manifest", (str(program), "--unsafe-no-sandbox")), ("glb", (str(tmp_path / "shop.glb"),))):
        server = Served(*args)
        try:
            out = drive(
                {
                    "url": server.url,
                    "steps": [
                        READY,
                        {"op": "frame"},
                        {"op": "screenshot", "selector": "#viewer-canvas", "path": str(tmp_path / f"{source}.png")},
                        {"op": "eval", "name": "ball", "expr": ball},
                        {"op": "eval", "name": "scale", "expr": "adslViewer.viewer.renderer.getPixelRatio()"},
                        {
                            "op": "eval",
                            "name": "glass",
                            "expr": "(m => [m.type, m.transparent, m.opacity, m.transmission])"
                            "(adslViewer.viewer.meshes.get('pane').material)",
                        },
                    ],
                },
                tmp_path,
            )
        finally:
            server.close()
        kind, transparent, opacity, transmission = out["glass"]
        assert kind == "MeshPhysicalMaterial" and transparent and opacity == pytest.approx(0.3)
        assert transmission == pytest.approx(0.9)  # the GLB's KHR_materials_transmission
        img = image(tmp_path / f"{source}.png")
        red = (img[..., 0] > 170) & (img[..., 1] < 80) & (img[..., 2] < 80)
        green = (img[..., 1] > 150) & (img[..., 0] < 80) & (img[..., 2] < 100)
        assert red.mean() > 0.002 and green.mean() > 0.002, f"{source}: the decal's two colours show"
        cols = np.arange(img.shape[1])
        assert cols[red.any(axis=0)].mean() < cols[green.any(axis=0)].mean(), f"{source}: red on the left"
        x, y, radius = (v * out["scale"] for v in out["ball"])
        yy, xx = np.mgrid[: img.shape[0], : img.shape[1]]
        disc = (xx - x) ** 2 + (yy - y) ** 2 < (0.7 * radius) ** 2
        lum = img[disc].mean(axis=1)
        assert disc.sum() > 200
        # measured: mean 126, std 25; without the room a metal shows only its highlight on black (mean 8)
        assert lum.mean() > 60 and lum.max() - lum.min() > 120 and lum.std() > 15, f"{source}: chrome reflects the room"
