"""The DSL documentation each role gets, cut to what it needs.

The Planner and the Coder get the full reference (the Coder also the
worked example; revising a program it wrote, the reference without its
example programs); the Debugger and the Code Critic get an API summary (the
conventions, every signature block and the pitfalls), about a fifth of the
size; the Image Critic gets none. Sections no model needs (how we differ from
the paper's implementation) are always left out, and the articulation
section only goes to articulated runs.
"""

from __future__ import annotations

import logging
import re
from functools import lru_cache

__all__ = ["full_reference", "api_summary", "worked_example", "reference_for"]

log = logging.getLogger(__name__)

_NEVER = ("Differences from",)  # section titles (prefixes) no model needs
_ALWAYS_WHOLE = ("Conventions", "Pitfalls", "Errors")  # kept in full in the summary


def _sections(text: str) -> tuple[str, list[tuple[str, str]]]:
    """(preamble, [(title, body)]) split at level-2 headings."""
    parts = re.split(r"(?m)^## ", text)
    out = []
    for part in parts[1:]:
        title, _, body = part.partition("\n")
        out.append((title.strip(), body))
    return parts[0], out


def _read(name: str) -> str | None:
    from adsl_mcp import docs

    try:
        return docs.reference() if name == "reference" else docs.example()
    except FileNotFoundError as exc:  # an incomplete install; the error hints still guide the Coder
        log.warning("%s", exc)
        return None


def _keep(title: str, articulated: bool) -> bool:
    if title.startswith(_NEVER):
        return False
    return articulated or "rticulat" not in title


@lru_cache(maxsize=2)
def full_reference(articulated: bool) -> str:
    text = _read("reference")
    if text is None:
        return "(the aDSL reference is not installed; use only names from `from adsl import *`)"
    preamble, sections = _sections(text)
    kept = [f"## {t}\n{b}" for t, b in sections if _keep(t, articulated)]
    return (preamble + "".join(kept)).strip() + "\n"


_EXAMPLES = re.compile(r"```python\n.*?```\n?", flags=re.DOTALL)


@lru_cache(maxsize=2)
def prose_reference(articulated: bool) -> str:
    """The full reference without its example programs: every rule and signature, no illustrations
    (for a Coder revising a program it already wrote)."""
    return re.sub(r"\n{3,}", "\n\n", _EXAMPLES.sub("", full_reference(articulated)))


@lru_cache(maxsize=2)
def api_summary(articulated: bool) -> str:
    """Conventions, signatures and pitfalls; the joint section's rules (not its examples) when articulated."""
    text = _read("reference")
    if text is None:
        return "(the aDSL reference is not installed)"
    _, sections = _sections(text)
    out = []
    for title, body in sections:
        if not _keep(title, articulated):
            continue
        if title.startswith(_ALWAYS_WHOLE):
            out.append(f"## {title}\n{body.strip()}")
            continue
        if "rticulat" in title:
            out.append(f"## {title}\n{_EXAMPLES.sub('', body).strip()}")
            continue
        blocks = re.findall(r"```text\n(.*?)```", body, flags=re.DOTALL)
        if blocks:
            out.append(f"## {title}\n" + "".join(blocks).strip())
    return "\n\n".join(out) + "\n"


@lru_cache(maxsize=1)
def worked_example() -> str:
    return _read("example") or ""


def reference_for(level: str, articulated: bool) -> str:
    """``full`` | ``prose`` | ``summary`` | ``none``."""
    if level == "full":
        return full_reference(articulated)
    if level == "prose":
        return prose_reference(articulated)
    if level == "summary":
        return api_summary(articulated)
    return ""
