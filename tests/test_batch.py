"""``adsl batch``: datasets from programs and prompts, on the local pool and on Ray.

Real sandbox, renderer, checker and exporters in worker processes; the model
is the scripted OpenAI-compatible server (behind the real SDK).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _agent_fakes import FakeEndpoint, Script
from external_tools import missing_tool
from test_agents_loop import APPROVE, APPROVE_CODE, PLAN, coder, table

from adsl_mcp.batch.cli import main as batch_main
from adsl_mcp.batch.engines import LocalEngine, RayEngine
from adsl_mcp.batch.items import BatchInputError, load_items
from adsl_mcp.batch.limits import Gate
from adsl_mcp.batch.run import DatasetInUse, run_batch
from adsl_mcp.batch.work import Job

# slow: whole batch runs: 10-106 s a test
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
TIMINGS = ("seconds",)
BROKEN = {
    "syntax_error": "from adsl import *\nscene = Cube((1, 1, 1)\n",
    "name_error": "from adsl import *\nscene = Cubee(1)\n",
    "bad_argument": "from adsl import *\nscene = Cube(-1)\n",
    "no_scene": "from adsl import *\nbox = Cube(1)\n",
    "endless": "from adsl import *\nwhile True:\n    pass\n",
    "not_an_asset": "from adsl import *\nscene = 42\n",
}


def _programs(folder: Path) -> Path:
    """30 programs: the ten examples, fourteen small valid ones, six broken ones."""
    folder.mkdir()
    for example in sorted((ROOT / "examples").glob("*.py"))[:10]:
        (folder / example.name).write_text(example.read_text())
    for i in range(14):
        (folder / f"stack_{i:02d}.py").write_text(
            "from adsl import *\n"
            f"base = Cube((0.4, 0.3, 0.05), center=(0, 0, 0.025), color=(0.{i % 9 + 1}, 0.4, 0.3))\n"
            f"boxes = stack_shapes([base] + [Cube((0.1, 0.1, 0.05)) for _ in range({i % 4 + 1})], axis='+z')\n"
            f'scene = Asset("stack_{i}")\n'
            'scene.attach_part("boxes", boxes)\n'
        )
    for name, source in BROKEN.items():
        (folder / f"zz_{name}.py").write_text(source)
    assert len(list(folder.glob("*.py"))) == 30
    return folder


def _index(out: Path) -> list[dict]:
    return [
        {k: v for k, v in json.loads(line).items() if k not in TIMINGS}
        for line in (out / "index.jsonl").read_text().splitlines()
    ]


def _files(out: Path) -> dict[str, list[str]]:
    return {
        p.name: sorted(str(f.relative_to(p)) for f in p.rglob("*") if f.is_file())
        for p in sorted((out / "items").iterdir())
    }


@pytest.fixture(scope="module")
def corpus(tmp_path_factory) -> Path:
    return _programs(tmp_path_factory.mktemp("corpus") / "programs")


@pytest.fixture(scope="module")
def local_dataset(corpus, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("local") / "ds"
    # mesh collision: convex decomposition of every curved part is the exporter's cost, not the batch's
    assert (
        batch_main(
            [
                str(corpus),
                "--out",
                str(out),
                "--render",
                "--size",
                "64",
                "--export",
                "glb,urdf",
                "--collision",
                "mesh",
                "--workers",
                "2",
                "--timeout",
                "3",
                "-q",
            ]
        )
        == 1
    )  # six broken programs
    return out


def test_run_mode_records_every_item_and_the_paper_table(local_dataset):
    index = _index(local_dataset)
    assert [r["id"] for r in index] == sorted(r["id"] for r in index)  # input order (file names)
    by_id = {r["id"]: r for r in index}
    assert len(by_id) == 30
    broken = {f"zz_{name}" for name in BROKEN}
    assert {i for i, r in by_id.items() if r["status"] == "failed"} == broken
    assert by_id["zz_syntax_error"]["error_type"] == "SyntaxError"
    assert by_id["zz_name_error"]["error_type"] == "NameError"
    assert "line 2" in by_id["zz_name_error"]["error"]
    assert by_id["zz_endless"]["error_type"] == "Timeout" or "time" in by_id["zz_endless"]["error"].lower()
    assert all(r["checks_passed"] > 0 for i, r in by_id.items() if i not in broken)
    chair = json.loads((local_dataset / "items" / "chair" / "record.json").read_text())
    assert {"program.py", "report.json", "scene.glb", "views.png", "urdf/robot.urdf"} <= set(chair["files"])
    assert (local_dataset / "items" / "chair" / "scene.glb").read_bytes()[:4] == b"glTF"
    summary = json.loads((local_dataset / "summary.json").read_text())
    assert summary["execution_success_rate"] == pytest.approx(24 / 30, abs=1e-4)
    assert summary["failed"] == 6 and sum(len(v) for v in summary["failures_by_type"].values()) == 6
    page = (local_dataset / "report.html").read_text()
    assert "execution success rate" in page and "80.0 %" in page and 'src="items/chair/views.png"' in page


def test_ray_engine_gives_the_same_dataset(corpus, local_dataset, tmp_path):
    try:
        import ray  # noqa: F401
    except ImportError:
        missing_tool("Ray (pip install -e '.[ray]')")
    out = tmp_path / "ds"
    job = Job(
        mode="run",
        out=str(out),
        render=True,
        size=64,
        formats=("glb", "urdf"),
        collision="mesh",
        limits={"timeout": 3.0},
    )
    result = run_batch(job, load_items(corpus, "run"), RayEngine(2))
    assert not result.interrupted
    assert _index(out) == _index(local_dataset)
    assert _files(out) == _files(local_dataset)
    for item, name in (("chair", "report.json"), ("stack_03", "report.json"), ("zz_bad_argument", "program.py")):
        assert (out / "items" / item / name).read_bytes() == (local_dataset / "items" / item / name).read_bytes()
    assert (out / "summary.json").read_text() == (local_dataset / "summary.json").read_text()


def test_report_opens_in_a_browser(local_dataset, tmp_path):
    chromium = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    if not Path(chromium).exists():
        missing_tool(f"Chromium at {chromium} (apt-get install chromium, or set $CHROMIUM)")
    shot = tmp_path / "report.png"
    subprocess.run(
        [
            chromium,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--no-first-run",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}",
            f"--screenshot={shot}",
            "--window-size=1200,900",
            (local_dataset / "report.html").as_uri(),
        ],
        capture_output=True,
        timeout=120,
        check=False,
    )
    from PIL import Image

    with Image.open(shot) as img:
        assert img.size == (1200, 900)
        colours = img.convert("RGB").getcolors(1 << 20)
    assert colours is not None and len(colours) > 50  # text, table and thumbnails, not a blank page


def test_an_existing_dataset_needs_resume(local_dataset, corpus):
    items = load_items(corpus, "run")
    with pytest.raises(DatasetInUse, match="--resume"):
        run_batch(Job(mode="run", out=str(local_dataset)), items, LocalEngine(1))
    # with --resume every item is finished already: nothing runs, nothing changes
    before = _index(local_dataset)
    result = run_batch(Job(mode="run", out=str(local_dataset)), items, LocalEngine(1), resume=True)
    assert result.skipped == 30 and _index(local_dataset) == before


@pytest.mark.parametrize(
    "line, needle",
    [
        ('{"id": "a b", "request": "x"}', "id 'a b' must be"),
        ('{"id": "a"}', 'needs "request"'),
        ("[1, 2]", "must be a JSON object"),
        ('{"id": "a", "request": "x"}\n{"id": "a", "request": "y"}', "repeats item 1"),
        ('{"id": "a", "request": "x", "colour": "red"}', "colour"),
    ],
)
def test_bad_prompt_files_name_the_line_and_the_fix(tmp_path, line, needle):
    path = tmp_path / "prompts.jsonl"
    path.write_text(line + "\n")
    with pytest.raises(BatchInputError, match=needle.replace("[", r"\[")):
        load_items(path, "create")


def test_usage_errors_exit_2(tmp_path, capsys):
    assert batch_main([str(tmp_path / "missing"), "--out", str(tmp_path / "o")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert batch_main([str(ROOT / "examples"), "--out", str(tmp_path / "o"), "--export", "fbx"]) == 2
    assert "--export fbx is not supported" in capsys.readouterr().err
    assert batch_main([str(ROOT / "examples"), "--out", str(tmp_path / "o"), "--workers", "0"]) == 2


def test_gate_bounds_calls_at_once_and_per_window():
    gate = Gate(2, rpm=3, window=0.5)
    assert gate.try_acquire() == 0 and gate.try_acquire() == 0
    assert gate.try_acquire() > 0  # two in flight already
    gate.release()
    assert gate.try_acquire() == 0
    gate.release()
    gate.release()
    wait = gate.try_acquire()  # three started within the window
    assert 0 < wait <= 0.5
    time.sleep(wait + 0.01)
    assert gate.try_acquire() == 0


# -- create mode ---------------------------------------------------------------------------------


def _prompts(path: Path, n: int) -> Path:
    path.write_text(
        "".join(json.dumps({"id": f"table_{i:02d}", "request": f"a dining table, number {i}"}) + "\n" for i in range(n))
    )
    return path


def _script(**kwargs) -> Script:
    return Script(
        {"planner": [PLAN], "coder": [coder(table())], "image_critic": [APPROVE], "code_critic": [APPROVE_CODE]},
        **kwargs,
    )


def _planned(script: Script) -> list[str]:
    """The item number in each Planner request, in order."""
    return [re.search(r"number (\d+)", c.seen).group(1) for c in script.by_role("planner")]


def _cli(prompts: Path, out: Path, fake: FakeEndpoint, *extra: str) -> subprocess.Popen:
    env = {**os.environ, **fake.env(), "PYTHONPATH": str(ROOT)}
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "adsl_mcp.cli",
            "batch",
            str(prompts),
            "--mode",
            "create",
            "--out",
            str(out),
            "--export",
            "glb",
            "--max-rounds",
            "2",
            "-q",
            *extra,
        ],
        env=env,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )  # its own group: a kill reaches the pool's children too


def test_create_resumes_after_a_kill_without_losing_or_repeating(tmp_path):
    prompts = _prompts(tmp_path / "prompts.jsonl", 12)
    out = tmp_path / "ds"
    script = _script(delay=0.05, fail_first=3)  # a rate-limited start: retried, never an item's failure
    with FakeEndpoint(script, "openai") as fake:
        first = _cli(prompts, out, fake, "--workers", "2")
        deadline = time.monotonic() + 600
        while len(list(out.glob("items/*/record.json"))) < 4:
            assert first.poll() is None, first.communicate()
            assert time.monotonic() < deadline, "no progress"
            time.sleep(0.2)
        os.killpg(first.pid, signal.SIGKILL)  # the batch and its worker processes, as a crash of the host would
        first.wait(30)
        done_before = {p.parent.name for p in out.glob("items/*/record.json")}
        assert 4 <= len(done_before) < 12
        planned_before = len(script.by_role("planner"))
        second = _cli(prompts, out, fake, "--workers", "2", "--resume")
        stdout, stderr = second.communicate(timeout=600)
        assert second.returncode == 0, stderr
    index = _index(out)
    assert [r["id"] for r in index] == [f"table_{i:02d}" for i in range(12)]
    assert all(r["status"] == "ok" and r["approved"] and r["rounds"] == 1 for r in index)
    redone = {f"table_{int(n):02d}" for n in _planned(script)[planned_before:]}
    assert not redone & done_before, "a finished item was planned again"
    assert redone | done_before == {r["id"] for r in index}
    assert not list(out.glob("items/.partial-*"))
    assert all(r["tokens_in"] == 11 * r["model_calls"] and r["model_calls"] >= 4 for r in index)
    assert f"{len(done_before)} kept from before" in stdout
    trace = json.loads((out / "items" / "table_03" / "trace.json").read_text())
    assert trace["runs"] and (out / "items" / "table_03" / "program.py").read_text() == table()


def test_create_respects_the_concurrency_and_rate_limits(tmp_path):
    prompts = _prompts(tmp_path / "prompts.jsonl", 4)
    out = tmp_path / "ds"
    script = _script(delay=0.5)
    with FakeEndpoint(script, "openai") as fake:
        env = fake.env()
        old = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        try:
            job = Job(mode="create", out=str(out), formats=("glb",), max_rounds=2, llm_env=dict(env))
            result = run_batch(job, load_items(prompts, "create"), LocalEngine(4, concurrency=2, rpm=4, rpm_window=2.0))
        finally:
            for k, v in old.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    assert result.summary["ok"] == 4, _index(out)
    spans = sorted(script.spans)
    assert len(spans) == 4 * 4  # planner, coder, two critics per item
    events = sorted([(s, 1) for s, _ in spans] + [(e, -1) for _, e in spans])
    running, peak = 0, 0
    for _, step in events:
        running += step
        peak = max(peak, running)
    assert peak <= 2  # four workers asked at once; the gate never let a third in
    # At most 4 starts per 2 s window: the 13th of 16 starts cannot come before three windows (6 s) after the
    # first. Unthrottled, two streams of eight 0.5 s calls start within about 3.5 s. A busy machine only
    # stretches the span, so this bound cannot fail by load (a count inside a short window did); the gate's
    # own per-window count is held by test_gate_bounds_calls_at_once_and_per_window.
    starts = [s for s, _ in spans]
    assert max(starts) - min(starts) >= 5.0, f"16 starts within {max(starts) - min(starts):.2f} s: not throttled"


def test_rate_limits_are_retried_with_backoff_and_counted():
    import anyio

    from adsl_mcp.agents.backends import BackendError, Message, OpenAIBackend
    from adsl_mcp.batch.limits import LimitedBackend

    async def ask(fails: int, retries: int):
        script = _script(fail_first=fails)
        with FakeEndpoint(script, "openai") as fake:
            inner = OpenAIBackend("scripted", base_url=fake.base_url, api_key="k", max_retries=0)
            backend = LimitedBackend(inner, Gate(1), retries=retries, backoff=0.01)
            try:
                return (
                    await backend.complete("role: planner\nplan it", [Message("user", ["a table"])], 100),
                    backend.usage,
                    script.requests,
                )
            except BackendError as exc:
                return exc, backend.usage, script.requests

    completion, usage, requests = anyio.run(ask, 3, 4)
    assert completion.text == PLAN and requests == 4
    assert (usage.calls, usage.retries, usage.input_tokens, usage.output_tokens) == (1, 3, 11, 7)
    error, usage, requests = anyio.run(ask, 3, 2)  # more refusals than retries: the item's error
    assert isinstance(error, BackendError) and "429" in str(error) and requests == 3 and usage.calls == 0


def test_readme_batch_commands_use_real_flags():
    import shlex

    from adsl_mcp.batch.cli import parser

    text = (ROOT / "README.md").read_text().replace("\\\n", " ")
    commands = [line.split("#")[0] for line in text.splitlines() if line.startswith("adsl batch ")]
    assert len(commands) >= 4
    for command in commands:
        args = parser().parse_args(shlex.split(command)[2:])  # argparse exits (fails the test) on a bad flag
        assert args.out is not None


def test_input_lines_cannot_name_files_outside_their_folder(tmp_path):
    """A dataset is made to be shared: a line naming /etc/... or ../.. copied that file into it."""
    secret = tmp_path / "secret.txt"
    secret.write_text("from adsl import *\n# private\nscene = Cube(1)\n")
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "ok.py").write_text("from adsl import *\nscene = Cube(1)\n")
    lines = tmp_path / "in" / "items.jsonl"
    for name in (str(secret), "../secret.txt"):
        lines.write_text(json.dumps({"id": "a", "path": name}) + "\n")
        with pytest.raises(BatchInputError, match="outside the input file's folder"):
            load_items(lines, "run")
        assert "# private" in load_items(lines, "run", outside_paths=True)[0].source
    lines.write_text(json.dumps({"id": "a", "request": "a chair", "image": "../secret.txt"}) + "\n")
    with pytest.raises(BatchInputError, match="image '../secret.txt' is outside"):
        load_items(lines, "create")
    lines.write_text(json.dumps({"id": "a", "path": "ok.py"}) + "\n")
    assert load_items(lines, "run")[0].source.startswith("from adsl")
    lines.write_text("[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(BatchInputError):
        load_items(lines, "run")


def test_resume_redoes_items_whose_record_is_forged_or_a_link(tmp_path):
    """--resume over a record of the wrong types or a planted link ended in a traceback."""
    (tmp_path / "in").mkdir()
    for name in ("a", "b"):
        (tmp_path / "in" / f"{name}.py").write_text("from adsl import *\nscene = Cube(1, center=(0, 0, 0.5))\n")
    out = tmp_path / "ds"
    items = load_items(tmp_path / "in", "run")
    run_batch(Job(mode="run", out=str(out)), items, LocalEngine(1))
    (out / "items" / "a" / "record.json").write_text(json.dumps({"id": "a", "status": "ok", "checks_failed": "x"}))
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (outside / "keep.txt").write_text("keep")
    shutil.rmtree(out / "items" / "b")
    (out / "items" / "b").symlink_to(outside)
    result = run_batch(Job(mode="run", out=str(out)), items, LocalEngine(1), resume=True)
    assert result.skipped == 0 and not result.interrupted
    assert (outside / "keep.txt").read_text() == "keep"  # the link was replaced, not followed
    assert not (out / "items" / "b").is_symlink()
    for name in ("a", "b"):
        assert json.loads((out / "items" / name / "record.json").read_text())["status"] == "ok"
