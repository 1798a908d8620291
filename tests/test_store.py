"""The asset store: versions, errors, concurrency and crash safety."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest

from adsl_mcp.store import Store, UnknownAssetError, UnknownVersionError, atomic_write


def test_versions_chain_and_read_back(tmp_path):
    store = Store(tmp_path)
    v1 = store.add_version("scene = 1\n", name="Coffee Table", files={"report.json": "{}"})
    assert v1.version == 1 and v1.parent is None and v1.ok
    assert v1.asset_id.startswith("coffee-table-")
    v2 = store.add_version(
        "scene = 2\n",
        asset_id=v1.asset_id,
        status="failed",
        error_type="NameError",
        error_message="name 'x' is not defined",
    )
    assert (v2.version, v2.parent, v2.status) == (2, 1, "failed")
    assert store.read_program(v1.asset_id) == "scene = 2\n"
    assert store.read_program(v1.asset_id, 1) == "scene = 1\n"
    assert store.read_json(v1.asset_id, 1, "report.json") == {}
    asset = store.get_asset(v1.asset_id)
    assert (asset.latest, asset.versions, asset.latest_status, asset.name) == (2, 2, "failed", "Coffee Table")
    assert [v.version for v in store.versions(v1.asset_id)] == [1, 2]


def test_reopen_sees_everything(tmp_path):
    ids = [Store(tmp_path).add_version(f"scene = {i}\n", name=f"a{i}").asset_id for i in range(3)]
    assets, total = Store(tmp_path).list_assets()
    assert total == 3 and {a.asset_id for a in assets} == set(ids)


def test_list_assets_filters_by_id_or_name(tmp_path):
    store = Store(tmp_path)
    for name in ("Oak Table", "Lamp", "table_50%_off"):
        store.add_version("scene = 1\n", name=name)
    assets, total = store.list_assets(query="TABLE")
    assert total == 2 and {a.name for a in assets} == {"Oak Table", "table_50%_off"}
    assert [a.name for a in store.list_assets(query="50%")[0]] == ["table_50%_off"]  # % is literal
    assert store.list_assets(query="_")[1] == 1  # _ is literal too (ids use '-')
    assert store.list_assets(query="chair") == ([], 0)


def test_unknown_asset_names_close_ids(tmp_path):
    store = Store(tmp_path)
    rec = store.add_version("scene = 1\n", name="lamp")
    with pytest.raises(UnknownAssetError, match="Did you mean") as exc:
        store.get_asset(rec.asset_id[:-1] + "x")
    assert "list_assets" in str(exc.value)
    with pytest.raises(UnknownAssetError, match="not a valid id"):
        store.get_asset("../etc")
    with pytest.raises(UnknownVersionError, match=r"versions are 1\.\.1"):
        store.get_version(rec.asset_id, 7)
    with pytest.raises(UnknownAssetError):
        store.add_version("x", asset_id="nope-000000")


def test_artifact_paths_cannot_escape(tmp_path):
    store = Store(tmp_path)
    rec = store.add_version("scene = 1\n")
    with pytest.raises(ValueError, match="stay inside"):
        store.write_artifact(rec.asset_id, 1, "../../evil", b"x")
    path = store.write_artifact(rec.asset_id, 1, "views/0.png", b"png")
    assert path.read_bytes() == b"png" and path.parent.name == "views"


def test_atomic_write_leaves_no_temp_files(tmp_path):
    atomic_write(tmp_path / "a.txt", "one")
    atomic_write(tmp_path / "a.txt", "two")
    assert (tmp_path / "a.txt").read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_concurrent_threads_get_distinct_versions(tmp_path):
    store = Store(tmp_path)
    asset = store.add_version("scene = 0\n").asset_id
    errors = []

    def writer(k):
        try:
            for i in range(10):
                store.add_version(f"scene = ({k}, {i})\n", asset_id=asset)
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(k,)) for k in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    versions = store.versions(asset)
    assert [v.version for v in versions] == list(range(1, 62))
    programs = {store.read_program(asset, v.version) for v in versions}
    assert len(programs) == 61  # no version overwrote another


WRITER = textwrap.dedent(
    """
    import sys
    from adsl_mcp.store import Store
    store = Store(sys.argv[1])
    asset = sys.argv[2]
    i = 0
    while True:
        i += 1
        store.add_version(f"scene = {i}\\n" + "# pad\\n" * 200, asset_id=asset,
                          files={"report.json": '{"i": %d}' % i, "scene.adsl": b"x" * 5000})
        if i == 1:
            print("started", flush=True)
    """
)


def _verify(root: Path) -> int:
    db = sqlite3.connect(root / "index.sqlite")
    assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    db.close()
    store = Store(root)
    count = 0
    for rec in store.iter_versions():
        program = store.read_program(rec.asset_id, rec.version)
        assert program.startswith("scene = ")
        d = store.version_dir(rec.asset_id, rec.version)
        if rec.version > 1:
            assert json.loads((d / "report.json").read_text())["i"] == int(program.split()[2])
            assert (d / "scene.adsl").stat().st_size == 5000
        count += 1
    return count


@pytest.mark.slow
def test_sigkill_leaves_index_and_committed_versions_intact(tmp_path):
    asset = Store(tmp_path).add_version("scene = 0\n", name="crash").asset_id
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    seen = 0
    for delay in (0.15, 0.3, 0.45, 0.6):
        procs = [
            subprocess.Popen([sys.executable, "-c", WRITER, str(tmp_path), asset], stdout=subprocess.PIPE, env=env)
            for _ in range(2)
        ]
        for p in procs:
            assert p.stdout.readline().strip() == b"started"
        time.sleep(delay)
        for p in procs:
            p.send_signal(signal.SIGKILL)
        for p in procs:
            p.wait()
            p.stdout.close()
        count = _verify(tmp_path)
        assert count > seen  # the writers made progress, and it all survived
        seen = count
    # the store keeps working after the crashes: numbering continues without gaps
    store = Store(tmp_path)
    rec = store.add_version("scene = 'after'\n", asset_id=asset)
    assert [v.version for v in store.versions(asset)] == list(range(1, rec.version + 1))
