"""The viewer without a browser: the manifest, its kinematics in JavaScript
(run by node), the HTTP routes, the store source, the CLI's errors and the
MCP App registration."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from external_tools import needs
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from adsl.scene import JointSpec, Link, Part, Scene
from adsl_mcp.viewer import UI_MIME_TYPE, UI_URI, ui_meta, viewer_manifest, viewer_resource_uri
from adsl_mcp.viewer.manifest import decode_array

# slow: a real App and server, the viewer in subprocesses
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
STATIC = ROOT / "adsl_mcp" / "viewer" / "static"


# -- random articulated scenes ------------------------------------------------
def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def random_scene(seed: int, links: int) -> tuple[Scene, dict[str, float]]:
    """A tree of ``links`` links on random joints (every type, tilted origins),
    one box per link, posed at random initial values; plus other random values."""
    import trimesh

    rng = np.random.default_rng(seed)
    link_list, joints, parts, values = [Link("base", "")], [], [], {}
    names = ["base"]
    for i in range(links):
        parent = names[rng.integers(len(names))]
        kind = ("revolute", "continuous", "prismatic", "fixed")[rng.integers(4)]
        origin = np.eye(4)
        origin[:3, :3] = _rotation(rng)
        origin[:3, 3] = rng.uniform(-1, 1, 3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        limit = None if kind in ("continuous", "fixed") else tuple(sorted(rng.uniform(-2, 2, 2)))
        name = f"j{i}"
        joints.append(JointSpec(name, kind, parent, name, origin, axis, limit=limit, path=name))
        link_list.append(Link(name, name, name))
        names.append(name)
        if kind != "fixed":
            values[name] = float(rng.uniform(*limit)) if limit else float(rng.uniform(-4, 4))
    for name in names:
        box = trimesh.creation.box(extents=rng.uniform(0.1, 0.5, 3))
        box.apply_translation(rng.uniform(-1, 1, 3))
        parts.append(Part(f"{name}/box", name, box.vertices, box.faces, color=tuple(rng.uniform(0, 1, 3))))
    scene = Scene("random", tuple(parts), links=tuple(link_list), joints=tuple(joints))
    initial = {
        n: float(rng.uniform(*j.limit)) if j.limit else float(rng.uniform(-3, 3))
        for n, j in ((j.name, j) for j in joints)
        if j.joint_type != "fixed"
    }
    return scene.posed(initial), values


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), links=st.integers(0, 4))
def test_manifest_meshes_are_link_local_and_json_clean(seed, links):
    scene, _ = random_scene(seed, links)
    manifest = viewer_manifest(scene, asset_id="a", version=3)
    text = json.dumps(manifest, allow_nan=False)  # strict JSON: the browser must parse it
    assert json.loads(text)["asset_version"] == 3
    frames = scene.link_frames()
    for part, entry in zip(scene.parts, manifest["parts"], strict=False):
        local = decode_array(entry["positions"], "<f4", 3).astype(float)
        world = local @ frames[part.link][:3, :3].T + frames[part.link][:3, 3]
        np.testing.assert_allclose(world, part.vertices, atol=1e-5)
        np.testing.assert_array_equal(decode_array(entry["indices"], "<u4", 3), part.faces)
        assert entry["box"] == part.bounds.tolist()
    for j, entry in zip(scene.joints, manifest["joints"], strict=False):
        np.testing.assert_allclose(np.reshape(entry["origin"], (4, 4)), j.origin)
        np.testing.assert_allclose(entry["axis_local"], j.axis_local)
        expected = {"fixed": None, "continuous": [-np.pi, np.pi]}.get(j.joint_type, list(j.limit or ()))
        assert entry["range"] == (pytest.approx(expected) if expected else None)


def test_manifest_rejects_what_is_not_a_scene():
    with pytest.raises(TypeError, match="needs an adsl.scene.Scene, got dict"):
        viewer_manifest({"parts": []})


@needs(shutil.which("node") is not None, "node missing (apt-get install nodejs)")
def test_javascript_kinematics_match_scene_link_frames(tmp_path):
    cases, expected = [], []
    for seed in range(60):
        scene, values = random_scene(seed, 1 + seed % 5)
        m = viewer_manifest(scene)
        cases.append({"manifest": {"links": m["links"], "joints": m["joints"]}, "values": values})
        expected.append((scene.link_frames(values), scene.link_frames(None)))
    shutil.copy(STATIC / "kinematics.js", tmp_path / "kinematics.mjs")
    (tmp_path / "cases.json").write_text(json.dumps(cases))
    (tmp_path / "run.mjs").write_text(
        "import { linkFrames } from './kinematics.mjs';\n"
        "import { readFileSync } from 'node:fs';\n"
        "const cases = JSON.parse(readFileSync(new URL('./cases.json', import.meta.url)));\n"
        "const out = cases.map((c) => [Object.fromEntries(linkFrames(c.manifest, c.values)),"
        " Object.fromEntries(linkFrames(c.manifest, null))]);\n"
        "process.stdout.write(JSON.stringify(out));\n"
    )
    proc = subprocess.run(["node", str(tmp_path / "run.mjs")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    for (posed, rest), (want_posed, want_rest) in zip(json.loads(proc.stdout), expected, strict=False):
        for name, frame in want_posed.items():
            np.testing.assert_allclose(np.reshape(posed[name], (4, 4)), frame, atol=1e-9)
            np.testing.assert_allclose(np.reshape(rest[name], (4, 4)), want_rest[name], atol=1e-9)


# -- HTTP routes ----------------------------------------------------------------
def _hinged_scene() -> Scene:
    """Three boxes on two random joints."""
    return random_scene(7, 2)[0]


@pytest.fixture
def client():
    from starlette.testclient import TestClient

    from adsl_mcp.viewer.server import single_scene_lookup, viewer_app
    from adsl_mcp.viewer.sources import StaticSource

    source = StaticSource(_hinged_scene(), "thing")
    with TestClient(viewer_app(single_scene_lookup(source), home="thing"), base_url="http://127.0.0.1:8000") as c:
        yield c


def test_routes_serve_page_manifest_and_vendored_three(client):
    home = client.get("/", follow_redirects=False)
    assert home.status_code == 307 and home.headers["location"] == "/view/thing/"
    assert client.get("/view/thing", follow_redirects=False).headers["location"] == "/view/thing/"
    page = client.get("/view/thing/")
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")
    assert '"three": "../_static/vendor/three.module.js"' in page.text
    assert "{{" not in page.text
    manifest = client.get("/view/thing/manifest.json").json()
    assert manifest["format"] == "adsl-viewer" and manifest["asset_id"] == "thing"
    for rel in (
        "main.js",
        "viewer.js",
        "kinematics.js",
        "vendor/three.module.js",
        "vendor/addons/controls/OrbitControls.js",
        "vendor/addons/loaders/GLTFLoader.js",
        "vendor/addons/utils/BufferGeometryUtils.js",
    ):
        r = client.get(f"/view/_static/{rel}")
        assert r.status_code == 200, rel
        assert r.headers["content-type"].startswith("text/javascript"), rel
    assert "SPDX-License-Identifier: MIT" in client.get("/view/_static/vendor/three.module.js").text[:300]
    glb = client.get("/view/thing/asset.glb")
    assert glb.status_code == 200 and glb.content[:4] == b"glTF"
    assert glb.headers["content-type"] == "model/gltf-binary"


def test_local_viewer_refuses_foreign_host_headers(client):
    for path in ("/", "/view/thing/", "/view/thing/manifest.json", "/view/thing/asset.glb", "/view/_static/main.js"):
        assert client.get(path, headers={"host": "evil.example:8000"}, follow_redirects=False).status_code == 421
    assert client.get("/view/thing/manifest.json", headers={"host": "localhost:8000"}).status_code == 200
    assert client.get("/view/thing/manifest.json", headers={"origin": "http://evil.example"}).status_code == 403
    assert client.get("/view/thing/manifest.json", headers={"origin": "http://127.0.0.1:8000"}).status_code == 200


def test_viewer_bound_to_all_interfaces_takes_any_host():
    from starlette.testclient import TestClient

    from adsl_mcp.viewer.server import single_scene_lookup, viewer_app
    from adsl_mcp.viewer.sources import StaticSource

    app = viewer_app(single_scene_lookup(StaticSource(_hinged_scene(), "thing")), host="0.0.0.0")
    with TestClient(app, base_url="http://lan-name:8000") as c:
        assert c.get("/view/thing/manifest.json").status_code == 200


def test_routes_refuse_bad_requests_with_reasons(client):
    for path in ("/view/_static/../server.py", "/view/_static/%2e%2e/server.py", "/view/_static/nope.js"):
        assert client.get(path).status_code == 404, path
    r = client.get("/view/other/manifest.json")
    assert r.status_code == 404 and "serves only 'thing', not 'other'" in r.text
    r = client.get("/view/thing/manifest.json?version=x")
    assert r.status_code == 400 and "version must be a positive integer or 'latest', got 'x'" in r.text
    r = client.get("/view/thing/manifest.json?version=2")
    assert r.status_code == 400 and "single scene with no versions" in r.text
    assert client.get("/view/thing/asset.glb?version=0").status_code == 400


def test_a_file_that_is_not_glb_is_refused(tmp_path):
    from adsl_mcp.viewer.sources import GlbSource, ViewerError

    (tmp_path / "fake.glb").write_bytes(b"PK\x03\x04")
    with pytest.raises(ViewerError, match="is not a binary glTF file \\(it starts with b'PK"):
        GlbSource(tmp_path / "fake.glb")


# -- the store source -----------------------------------------------------------
@pytest.fixture
def store(tmp_path):
    from adsl_mcp.store import Store

    return Store(tmp_path / "ws")


def test_store_source_picks_the_latest_working_version(store):
    from adsl_mcp.viewer.sources import StoreSource, ViewerError

    v1 = store.add_version("# 1", name="box", files={"scene.adsl": _hinged_scene().to_bytes()})
    store.add_version(
        "# 2",
        asset_id=v1.asset_id,
        status="failed",
        error_type="NameError",
        error_message="name 'cubee' is not defined",
    )
    source = StoreSource(_app(store), v1.asset_id)
    m = source.manifest()
    assert m["asset_version"] == 1
    assert [(v["version"], v["status"]) for v in m["versions"]] == [(1, "ok"), (2, "failed")]
    with pytest.raises(ViewerError, match="version 2 of .* failed to run \\(NameError: name 'cubee'"):
        source.manifest(2)
    with pytest.raises(ViewerError, match="has no version 9; its versions are 1..2"):
        source.manifest(9)
    store.add_version("# 3", asset_id=v1.asset_id, files={"scene.adsl": _hinged_scene().to_bytes()})
    assert source.manifest(1)["versions"][-1]["version"] == 3  # history is fresh, mesh cached
    try:  # the GLB is the version's export, written once by a post-processing worker and then served
        data = source.glb(1)
        assert data[:4] == b"glTF" and data == store.artifact_path(v1.asset_id, 1, "exports/scene.glb").read_bytes()
        with pytest.raises(ViewerError, match="version 2 of .* failed to run"):
            source.glb(2)
    finally:
        source.app.close()
    with pytest.raises(ViewerError, match="unknown asset_id 'nope'") as err:
        StoreSource(_app(store), "nope")
    assert err.value.status == 404


def test_store_source_explains_an_asset_that_never_ran(store):
    from adsl_mcp.viewer.sources import StoreSource, ViewerError

    rec = store.add_version("x", name="broken", status="failed", error_type="SyntaxError", error_message="bad")
    with pytest.raises(ViewerError, match="no version that ran successfully; fix the program"):
        StoreSource(_app(store), rec.asset_id).manifest()


def _app(store):
    from adsl_mcp.app import App
    from adsl_mcp.config import ServerConfig

    return App(ServerConfig(workspace=store.root), store)


def test_viewer_routes_need_the_app(store):
    from adsl_mcp.viewer import viewer_routes

    with pytest.raises(TypeError, match="needs the server App, got int"):
        viewer_routes(3)
    with pytest.raises(TypeError, match="needs the server App, got Store"):
        viewer_routes(store)


# -- the CLI ----------------------------------------------------------------------
def test_cli_says_what_it_could_not_open(tmp_path, capsys):
    from adsl_mcp.viewer.cli import main

    assert main([str(tmp_path / "missing.py"), "--no-browser"]) == 2
    assert "no such file" in capsys.readouterr().err
    (tmp_path / "model.stl").write_text("solid")
    assert main([str(tmp_path / "model.stl"), "--no-browser"]) == 2
    assert (
        "expected an aDSL program (.py), a saved scene (.adsl) or a binary glTF (.glb), got '.stl'"
        in capsys.readouterr().err
    )
    (tmp_path / "bad.adsl").write_bytes(b"not a zip")
    assert main([str(tmp_path / "bad.adsl"), "--no-browser"]) == 2
    assert "is not a readable scene file" in capsys.readouterr().err
    assert main(["some-asset", "--workspace", str(tmp_path / "empty"), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert "'some-asset' is not a file, a stored asset or a bundled example (there is no asset store at" in err
    assert "laptop" in err  # the examples are listed


def test_cli_resolves_stored_assets_then_examples(tmp_path):
    from adsl_mcp.store import Store
    from adsl_mcp.viewer.cli import resolve_target
    from adsl_mcp.viewer.sources import StoreSource, ViewerError

    store = Store(tmp_path / "ws")
    rec = store.add_version("# box", name="box", files={"scene.adsl": _hinged_scene().to_bytes()})
    assert isinstance(resolve_target(rec.asset_id, tmp_path / "ws"), StoreSource)
    example = resolve_target("laptop", tmp_path / "ws", unsafe=True)  # bundled, trusted
    try:  # run through an App over a scratch store, so the viewer reads it like a stored asset
        assert isinstance(example, StoreSource) and example.manifest()["joints"]
        assert example.glb()[:4] == b"glTF"  # written by a post-processing worker
    finally:
        example.app.close()
    with pytest.raises(ViewerError, match="the store at .* says: unknown asset_id 'nope'"):
        resolve_target("nope", tmp_path / "ws")


def test_cli_reports_the_program_error_with_its_line(tmp_path, capsys):
    from adsl_mcp.viewer.cli import main

    program = tmp_path / "typo.py"
    program.write_text(
        "from adsl import *\nthing = Asset(label='x')\nthing.attach_part('a', cubee((1, 1, 1)))\nscene = thing\n"
    )
    assert main([str(program), "--no-browser", "--unsafe-no-sandbox"]) == 2
    err = capsys.readouterr().err
    assert "typo.py failed" in err and "cubee" in err and "line 3" in err


# -- MCP App registration ---------------------------------------------------------
def test_ui_meta_links_tools_to_the_app():
    assert ui_meta() == {"ui": {"resourceUri": "ui://adsl/viewer"}}
    assert viewer_resource_uri("lamp", 4) == "adsl://assets/lamp/v/4/viewer.json"


async def test_server_offers_the_app_and_the_manifest_resource(tmp_path):
    from mcp import Client, MCPError

    from adsl_mcp.config import ServerConfig
    from adsl_mcp.server import build_server

    server = build_server(ServerConfig(workspace=tmp_path))
    try:
        rec = server.adsl_app.store.add_version("# lamp", name="lamp", files={"scene.adsl": _hinged_scene().to_bytes()})
        async with Client(server) as c:
            listed = {r.uri: r for r in (await c.list_resources()).resources}
            assert listed[UI_URI].mime_type == UI_MIME_TYPE
            templates = [t.uri_template for t in (await c.list_resource_templates()).resource_templates]
            assert "adsl://assets/{asset_id}/v/{version}/viewer.json" in templates
            html = (await c.read_resource(UI_URI)).contents[0]
            assert html.mime_type == UI_MIME_TYPE and html.text.startswith("<!doctype html>")
            assert "<script src" not in html.text and "<link " not in html.text  # nothing to fetch
            assert "import " not in html.text.split('<script type="module">')[1].split("const __modules")[0]
            assert len(html.text.encode()) < 1024 * 1024  # under the SDK's 1 MiB SSE event limit
            manifest = json.loads((await c.read_resource(viewer_resource_uri(rec.asset_id, 1))).contents[0].text)
            assert manifest["asset_id"] == rec.asset_id and len(manifest["parts"]) == 3
            with pytest.raises(MCPError, match="has no version 5"):
                await c.read_resource(viewer_resource_uri(rec.asset_id, 5))
    finally:
        server.adsl_app.close()


def test_http_app_of_the_server_serves_the_page(tmp_path):
    from starlette.testclient import TestClient

    from adsl_mcp.config import ServerConfig
    from adsl_mcp.server import build_server

    server = build_server(ServerConfig(workspace=tmp_path))
    try:
        rec = server.adsl_app.store.add_version("# lamp", name="lamp", files={"scene.adsl": _hinged_scene().to_bytes()})
        with TestClient(server.streamable_http_app(), base_url="http://127.0.0.1:8000") as c:
            assert c.get(f"/view/{rec.asset_id}/").status_code == 200
            assert c.get(f"/view/{rec.asset_id}/manifest.json").json()["asset_version"] == 1
            assert c.get("/view/nope/manifest.json").status_code == 404
            assert c.get(f"/view/{rec.asset_id}/", headers={"host": "evil.example:8000"}).status_code == 421
    finally:
        server.adsl_app.close()
