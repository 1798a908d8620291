"""The viewer follows an asset live, in a real headless Chromium: the browser page and the
MCP App inside a host show each new stored version until the user picks one by hand.

Shares the page driver and the laptop of :mod:`test_viewer_browser`.
"""

from __future__ import annotations

import json

import pytest
from test_viewer_browser import READY, Served, _browser_tools, _host_page, drive, laptop

# slow: headless Chromium: 18-50 s a test
pytestmark = pytest.mark.slow

__all__ = ["_browser_tools"]  # the module's autouse fixture: skip (or fail in CI) without the browser tools


class _StoreWriter:
    """A loopback endpoint the page's script calls (``GET /add/<n>``) to store the
    next version of an asset while the page is open: the test's way to say
    "a new version arrives now" from inside a driver plan."""

    def __init__(self, store, asset_id: str, versions: dict[int, str]):
        import http.server
        import threading

        writer = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                n = int(self.path.rsplit("/", 1)[-1])
                store.add_version(f"# v{n}", asset_id=asset_id, files={"scene.adsl": versions[n]})
                writer.added.append(n)
                self.send_response(204)
                self.send_header("Access-Control-Allow-Origin", "*")
                self.end_headers()

            def log_message(self, *args):
                pass

        self.added: list[int] = []
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}"
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


def _add(writer: _StoreWriter, n: int) -> dict:
    return {"op": "eval", "name": f"added_{n}", "expr": f"fetch('{writer.url}/add/{n}').then(r => r.status)"}


def _shows(version: int) -> dict:
    return {"op": "wait", "expr": f"adslViewer.ready && adslViewer.manifest.asset_version === {version}"}


def test_the_page_follows_new_versions_until_one_is_picked_by_hand(tmp_path):
    from adsl_mcp.store import Store

    store = Store(tmp_path / "ws")
    v1 = store.add_version("# v1", name="laptop", files={"scene.adsl": laptop(0.3, keyboard=False).to_bytes()})
    writer = _StoreWriter(store, v1.asset_id, {2: laptop(1.0).to_bytes(), 3: laptop(1.5).to_bytes()})
    server = Served(v1.asset_id, "--workspace", str(tmp_path / "ws"))
    # two checks' worth of waiting: what would have been shown by then has been
    idle = {
        "op": "eval",
        "name": "idle",
        "expr": "new Promise(r => setTimeout(r, 2 * adslViewer.viewer.followEvery + 500))",
    }
    try:
        out = drive(
            {
                "url": server.url,
                "steps": [
                    READY,
                    {
                        "op": "eval",
                        "name": "start",
                        "expr": "[adslViewer.manifest.asset_version, adslViewer.following, document.getElementById('follow-latest').checked]",
                    },
                    _add(writer, 2),
                    _shows(2),
                    {
                        "op": "eval",
                        "name": "second",
                        "expr": "[adslViewer.paths.length, [...document.querySelectorAll('#version-select option')].map(o => o.value)]",
                    },
                    {
                        "op": "eval",
                        "name": "picked",
                        "expr": "(() => { const s = document.getElementById('version-select'); s.value = '1'; s.dispatchEvent(new Event('change')); return adslViewer.following; })()",
                    },
                    _shows(1),
                    _add(writer, 3),
                    idle,
                    {"op": "eval", "name": "pinned", "expr": "adslViewer.manifest.asset_version"},
                    {"op": "click", "selector": "#follow-latest"},
                    _shows(3),
                    {"op": "eval", "name": "last", "expr": "[adslViewer.following, adslViewer.joints.lid]"},
                ],
            },
            tmp_path,
        )
    finally:
        server.close()
        writer.close()
    assert out["start"] == [1, True, True]  # opened without ?version=: following
    assert out["second"] == [4, ["1", "2"]]  # the new version's parts and history
    assert out["picked"] is False and out["pinned"] == 1 and writer.added == [2, 3]
    assert out["last"][0] is True


def test_mcp_app_follows_the_asset_through_the_host(tmp_path):
    from adsl_mcp.viewer import viewer_manifest, viewer_resource_uri

    def history(n):
        return [{"version": v, "status": "ok"} for v in range(1, n + 1)]

    manifests = {
        n: json.dumps(
            viewer_manifest(laptop(0.3 * n, keyboard=n > 1), asset_id="laptop", version=n, versions=history(n))
        )
        for n in (1, 2)
    }
    resources = {
        viewer_resource_uri("laptop", 1): manifests[1],
        "adsl://assets/laptop": json.dumps({"versions": history(1)}),
    }
    result = {"content": [], "structuredContent": {"asset_id": "laptop", "version": 1}, "isError": False}
    # the new version is stored, and the host forwards the server's notification to the App
    v2_uri, v2, assets = (
        json.dumps(x) for x in (viewer_resource_uri("laptop", 2), manifests[2], json.dumps({"versions": history(2)}))
    )
    arrive = (
        f"(() => {{ RESOURCES[{v2_uri}] = {v2}; RESOURCES['adsl://assets/laptop'] = {assets};"
        " send({method: 'notifications/resources/updated', params: {uri: 'adsl://assets/laptop'}}); })()"
    )
    out = drive(
        {
            "url": _host_page(tmp_path, result, resources),
            "frame": "app",
            "steps": [
                READY,
                {"op": "eval", "name": "first", "expr": "[adslViewer.manifest.asset_version, adslViewer.following]"},
                {"op": "eval", "name": "arrive", "expr": arrive, "frame": None},
                _shows(2),
                {"op": "eval", "name": "parts", "expr": "adslViewer.paths.length"},
                {"op": "eval", "name": "log", "expr": "window.parent.hostLog", "frame": None},
            ],
        },
        tmp_path,
    )
    assert out["first"] == [1, True]
    assert out["parts"] == 4
    assert "resources/read" in out["log"]
