"""The self-contained MCP App page: the viewer with three.js inlined.

Hosts render ``ui://`` resources in a sandboxed iframe whose default CSP
allows inline scripts but no network, no ``data:`` or ``blob:`` scripts. So
the ES modules (three.js, OrbitControls, the viewer) are linked here into one
inline module: each becomes a function whose ``return`` replaces its exports,
and each ``import`` becomes a destructuring of the module it names. The
rewriting is only meant for the files listed in ``_MODULES``; the browser
tests load the result, so a change in three.js that breaks it fails a test.
"""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

from .server import STATIC_DIR

__all__ = ["app_html", "bundle_modules"]

# key, file, in dependency order; imports are resolved by the file's basename.
_MODULES = (
    ("three", "vendor/three.module.min.js"),
    ("OrbitControls", "vendor/addons/controls/OrbitControls.js"),
    ("RoomEnvironment", "vendor/addons/environments/RoomEnvironment.js"),
    ("kinematics", "kinematics.js"),
    ("mesh", "mesh.js"),
    ("viewer", "viewer.js"),
    ("mcp-app", "mcp-app.js"),
)

_IMPORT_NAMED = re.compile(r"import\s*\{([^}]*)\}\s*from\s*['\"]([^'\"]+)['\"]\s*;?")
_IMPORT_STAR = re.compile(r"import\s*\*\s*as\s+([\w$]+)\s+from\s*['\"]([^'\"]+)['\"]\s*;?")
_EXPORT_DECL = re.compile(r"^export\s+((?:async\s+)?function\*?|class|const|let|var)\s+([\w$]+)", re.M)
_EXPORT_LIST = re.compile(r"export\s*\{([^}]*)\}\s*;?\s*$")


def _module_key(spec: str) -> str:
    return "three" if spec == "three" else Path(spec).stem


def _pairs(names: str) -> list[tuple[str, str]]:
    """``a, b as c`` -> [(a, a), (b, c)] as (local, exported)."""
    out = []
    for item in names.split(","):
        item = item.strip()
        if not item:
            continue
        local, _, exported = item.partition(" as ")
        out.append((local.strip(), (exported or local).strip()))
    return out


def _wrap(key: str, source: str, known: set[str]) -> str:
    def need(spec: str) -> str:
        k = _module_key(spec)
        if k not in known:
            raise ValueError(f"module {key!r} imports {spec!r}, which is not bundled before it")
        return k

    def named(m: re.Match) -> str:
        fields = ", ".join(local if local == exp else f"{local}: {exp}" for local, exp in _pairs(m.group(1)))
        return f"const {{ {fields} }} = __modules[{json.dumps(need(m.group(2)))}];"

    source = _IMPORT_NAMED.sub(named, source)
    source = _IMPORT_STAR.sub(lambda m: f"const {m.group(1)} = __modules[{json.dumps(need(m.group(2)))}];", source)
    exports: list[tuple[str, str]] = [(m.group(2), m.group(2)) for m in _EXPORT_DECL.finditer(source)]
    source = _EXPORT_DECL.sub(lambda m: f"{m.group(1)} {m.group(2)}", source)
    tail = _EXPORT_LIST.search(source)
    if tail:
        exports += _pairs(tail.group(1))
        source = source[: tail.start()]
    if re.search(r"^\s*(import|export)\b", source, re.M):
        raise ValueError(f"module {key!r} has an import/export form the bundler does not handle")
    returned = ", ".join(f"{json.dumps(exp)}: {local}" for local, exp in exports)
    return f"__modules[{json.dumps(key)}] = (() => {{\n{source}\nreturn {{ {returned} }};\n}})();\n"


@functools.lru_cache(maxsize=1)
def bundle_modules() -> str:
    """All viewer modules linked into one classic-scope script body."""
    parts = ["const __modules = {};\n"]
    known: set[str] = set()
    for key, rel in _MODULES:
        parts.append(_wrap(key, (STATIC_DIR / rel).read_text("utf-8"), known))
        known.add(key)
    return "".join(parts).replace("</script", "<\\/script")


@functools.lru_cache(maxsize=1)
def app_html() -> str:
    """The ``ui://adsl/viewer`` document: one HTML file, no external fetches."""
    css = (STATIC_DIR / "viewer.css").read_text("utf-8")
    return (
        '<!doctype html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        "<title>aDSL viewer</title>\n"
        f'<style>\n{css}</style>\n</head>\n<body>\n<div id="app"></div>\n'
        f'<script type="module">\n{bundle_modules()}</script>\n</body>\n</html>\n'
    )
