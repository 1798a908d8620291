"""Per-run limits from flags and environment: `adsl-mcp`, `adsl run`, ServerConfig -> sandbox."""

from __future__ import annotations

import pytest

from adsl_mcp.app import App, limits_problem, sandbox_config
from adsl_mcp.cli import main as adsl_main
from adsl_mcp.config import LIMIT_FLAGS
from adsl_mcp.sandbox.config import LIMIT_VARIABLES, SandboxConfig, parse_limit
from adsl_mcp.server import _parser, config_from_args

# slow: starts sandboxes with each configuration
pytestmark = pytest.mark.slow

MiB = 1 << 20

THREE_PARTS = (
    "from adsl import *\n"
    "root = Asset(label='row')\n"
    "for i in range(3):\n"
    "    root.attach_part(f'p{i}', translate_shape(cube((0.1, 0.1, 0.1)), (0.2 * i, 0, 0.05)))\n"
    "scene = root\n"
)
TWO_PARTS = THREE_PARTS.replace("range(3)", "range(2)")


def _server_config(*argv: str) -> SandboxConfig:
    """What the sandbox gets from `adsl-mcp ARGV` (and the current environment)."""
    config = config_from_args(_parser().parse_args(list(argv)))
    assert limits_problem(config) is None
    return sandbox_config(config)


@pytest.mark.parametrize(
    "argv, field, expected",
    [
        (["--timeout", "12.5"], "timeout", 12.5),
        (["--memory", "1024"], "memory", 1024 * MiB),  # a bare number is MiB
        (["--memory", "1.5G"], "memory", 1536 * MiB),
        (["--max-output", "64K"], "max_output", 64 * 1024),
        (["--max-output", "4096"], "max_output", 4096),  # a bare number is bytes
        (["--max-output", "2M"], "max_output", 2 * MiB),
        (["--max-parts", "7"], "max_parts", 7),
        (["--max-triangles", "5000"], "max_triangles", 5000),
    ],
)
def test_each_limit_flag_reaches_the_sandbox_config(argv, field, expected, monkeypatch):
    for variable in LIMIT_VARIABLES.values():
        monkeypatch.delenv(variable, raising=False)
    cfg = _server_config(*argv)
    assert getattr(cfg, field) == expected
    untouched = SandboxConfig(workers=1)
    for other in LIMIT_VARIABLES:
        if other != field:
            assert getattr(cfg, other) == getattr(untouched, other), other


def test_a_flag_wins_over_its_variable_and_a_bad_variable_it_replaces_is_not_read(monkeypatch):
    for variable, value in {
        "ADSL_MCP_MAX_PARTS": "3",
        "ADSL_MCP_MEMORY": "lots",
        "ADSL_MCP_MAX_TRIANGLES": "800",
    }.items():
        monkeypatch.setenv(variable, value)
    cfg = _server_config("--max-parts", "9", "--memory", "512")
    assert (cfg.max_parts, cfg.memory, cfg.max_triangles) == (9, 512 * MiB, 800)


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["--timeout", "0"],
            "argument --timeout: '0' is out of range: give a number of seconds, more than 0 and at most 3600",
        ),
        (["--timeout", "soon"], "argument --timeout: 'soon' is not a number: give a number of seconds"),
        (
            ["--memory", "100"],
            ("argument --memory: '100' is out of range: give MiB, or a size like '512M' or '2G', at least 256 MiB"),
        ),
        (
            ["--max-output", "lots"],
            (
                "argument --max-output: 'lots' is not a size: give bytes, or a size like '64K' "
                "or '1M', at least 1024 bytes"
            ),
        ),
        (["--max-output", "512"], "argument --max-output: '512' is out of range"),
        (["--max-parts", "0"], "argument --max-parts: '0' is out of range: give a whole number of parts, at least 1"),
        (
            ["--max-triangles", "1.5"],
            ("argument --max-triangles: '1.5' is not a whole number: give a whole number of triangles, at least 1"),
        ),
    ],
)
def test_bad_flags_are_usage_errors_naming_flag_value_and_range(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        _parser().parse_args(argv)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    # `adsl run` shares the flags and exits 2 the same way
    assert adsl_main(["run", "chair", "--out", "unused", *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_bad_variable_is_named_in_adsl_run_errors(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("ADSL_MCP_MAX_TRIANGLES", "many")
    assert adsl_main(["run", "chair", "--out", str(tmp_path), "-q"]) == 2
    err = capsys.readouterr().err
    assert "ADSL_MCP_MAX_TRIANGLES='many' is not a whole number: give a whole number of triangles, at least 1" in err
    assert "--timeout" not in err and "--memory" not in err


def test_help_lists_every_limit_with_its_variable_and_the_sandbox_default():
    text = _parser().format_help()
    defaults = SandboxConfig(workers=1)
    for limit in LIMIT_FLAGS:
        assert limit.flag in text
        assert LIMIT_VARIABLES[limit.sandbox_field] == limit.variable
        # the default the help shows is the sandbox's, read the way the flag reads it
        assert parse_limit(limit.sandbox_field, limit.default) == getattr(defaults, limit.sandbox_field), limit.flag
        assert f"${limit.variable}, else {limit.default})" in " ".join(text.split())
    assert "MiB" in text.split("--memory MIB", 2)[2].split("--max-output")[0]


def test_desktop_config_keeps_the_limit_flags(tmp_path, capsys):
    import json

    from adsl_mcp.server import main

    main(["--claude-desktop-config", "--workspace", str(tmp_path), "--max-parts", "50", "--memory", "1G"])
    args = json.loads(capsys.readouterr().out)["mcpServers"]["adsl"]["args"]
    assert args[args.index("--max-parts") + 1] == "50" and args[args.index("--memory") + 1] == "1024"


def test_lowered_max_parts_from_the_flag_fails_a_bigger_scene(tmp_path, monkeypatch):
    monkeypatch.delenv("ADSL_MCP_MAX_PARTS", raising=False)
    config = config_from_args(
        _parser().parse_args(["--workspace", str(tmp_path), "--workers", "1", "--max-parts", "2"])
    )
    app = App(config)
    try:
        fits = app.run(TWO_PARTS)
        assert fits.ok, fits.error
        ex = app.run(THREE_PARTS)
    finally:
        app.close()
    assert not ex.ok
    assert ex.error.type == "PartLimit"
    assert ex.error.message.endswith("more than the limit of 2")


def test_lowered_max_parts_from_the_environment_fails_adsl_run(tmp_path, monkeypatch, capsys):
    program = tmp_path / "row.py"
    program.write_text(THREE_PARTS)
    monkeypatch.setenv("ADSL_MCP_MAX_PARTS", "2")
    assert adsl_main(["run", str(program), "--out", str(tmp_path / "out"), "-q"]) == 1
    err = capsys.readouterr().err
    assert "PartLimit" in err and "more than the limit of 2" in err
