"""A machine without a usable EGL driver: images fail with advice, the rest works.

Simulated for real in a fresh interpreter: glvnd is pointed at a vendor file
that does not exist, so EGL finds no driver, as on a machine without Mesa.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

# slow: a server without EGL in a subprocess
pytestmark = pytest.mark.slow

PROBE = r"""
import asyncio, json, sys, tempfile
from mcp import Client
from adsl_mcp.app import App
from adsl_mcp.config import ServerConfig
from adsl_mcp.server import build_server

async def main():
    app = App(ServerConfig(workspace=tempfile.mkdtemp(), workers=1))
    server = build_server(app.config, app=app)
    out = {}
    async with Client(server) as c:
        r = await c.call_tool("run_program", {"source": "from adsl import *\nscene = Cube(1, center=(0, 0, 0.5))\n"})
        out["run"] = [r.is_error, r.structured_content["ok"], r.content[0].text]
        asset = r.structured_content["asset_id"]
        r = await c.call_tool("render_views", {"asset_id": asset, "size": 64})
        out["render"] = [r.is_error, r.content[0].text]
        r = await c.call_tool("export_asset", {"asset_id": asset, "format": "glb"})
        out["export"] = [r.is_error]
    app.close()
    print(json.dumps(out))

asyncio.run(main())
"""


def test_without_egl_images_fail_with_the_packages_to_install_and_the_rest_works():
    env = dict(os.environ, __EGL_VENDOR_LIBRARY_FILENAMES="/nonexistent/egl_vendor.json")
    proc = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    ran_ok, stored, run_text = out["run"]
    assert not ran_ok and stored  # the program ran and was stored; only its picture is missing
    assert "render failed" in run_text and "offscreen rendering is not available" in run_text
    failed, text = out["render"]
    assert failed and "offscreen rendering is not available on this machine: EGL could not be set up" in text
    assert "libegl1 libegl-mesa0 libgl1-mesa-dri libgles2" in text
    assert "internal error" not in text
    assert out["export"] == [False]
