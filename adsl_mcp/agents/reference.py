"""The DSL documentation each role gets, cut to what it needs and complete in itself.

The models behind the loop have no tools: whatever a role needs must be in
its prompt, and nothing may point to a document it cannot read. From the
package reference (``adsl/docs/reference.md``) this module builds:

* ``coder``: every rule and signature, the example programs left out (the
  Coder's first round also gets one whole program: the worked example, or
  for an articulated request the articulation section's own examples);
* ``summary``: the conventions, every signature block, the articulation
  rules and the pitfalls (the API's meaning, not its examples), for the
  Planner, the Debugger and a Coder revising its program;
* ``critic``: the summary without the articulation rules a reviewer never
  applies (renaming, link bookkeeping), for the Code Critic;
* ``full``: the reference as served to tool-using hosts, for comparison.

Every level carries a compact shapes section (how ``revolve``, ``extrude``,
``sweep``, ``spline_points`` and ``wall=`` place and orient what they make);
an example's lead-in sentence ("A drawer that slides out ...:") goes with
its example; pointers to resources are dropped; sections no model needs (how
we differ from the paper, how to evaluate outside the host) are left out;
the articulation section only goes to articulated runs.
"""

from __future__ import annotations

import logging
import re
from functools import lru_cache

__all__ = ["full_reference", "coder_reference", "api_summary", "worked_example", "reference_for", "SHAPES_BRIEF"]

log = logging.getLogger(__name__)

_NEVER = ("Differences from", "Evaluation", "Errors")  # section titles (prefixes) no loop model needs
_ALWAYS_WHOLE = ("Conventions", "Pitfalls")  # kept in full in the summary
_AFTER_SHAPES = "Profiles and profile solids"  # the shapes brief follows this section

# How the profile solids place and orient what they make: what the Coder got wrong without
# the shapes document (tested against the DSL in tests/test_agents_prompts.py).
SHAPES_BRIEF = """\
## Profile solids: placement and orientation
- `spline_points(points)` returns a numpy array, one row per point ((x, y) or (x, y, z)), passing
  through every control point; use it as a profile, a `wall=` curve or a sweep path, and wrap a
  closed one in `Polygon(...)` for an outline.
- `revolve(profile)`: the profile is in the (r, z) half-plane, r >= 0 the distance from the axis,
  z the height along it measured from `center` (not centred: a profile from z = 0 up stands on
  `center`); points at r = 0 close the solid on the axis.
- `extrude(profile, height)` is centred on `center` along `axis`, like `Cylinder(height=...)`;
  `loft` heights are measured from `center`.
- `wall=t` with an open point curve: the curve is the outer surface and the wall lies inside it;
  for `revolve` an end on the axis becomes a floor, an end off the axis an open rim.
- `sweep(profile, path)`: the profile's origin rides on the path and the profile stays
  perpendicular to it without twisting; a profile with a hole makes a pipe; corners are mitred.
- `hull(*shapes)` is one convex solid around its operands.
"""

# Sentences that send the model to a document it cannot open (it has no tools).
_POINTER = re.compile(r"\s*(?:Read|See|Call)\b[^.\n]*`(?:adsl://|get_dsl_reference)[^.]*\.")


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
    kept = []
    for title, body in sections:
        if _keep(title, articulated):
            kept.append(f"## {title}\n{_POINTER.sub('', body)}")
            if title.startswith(_AFTER_SHAPES):
                kept.append(SHAPES_BRIEF + "\n")
    return (preamble + "".join(kept)).strip() + "\n"


_EXAMPLES = re.compile(r"```python\n.*?```\n?", flags=re.DOTALL)
# An example with the paragraph that leads into it ("A drawer that slides out of the front:"):
# without the example the lead-in would dangle.
# A paragraph right after it that varies it ("With `axis="+x"` the same lid ...") goes too.
_LED_EXAMPLE = re.compile(
    r"(?:^[^\n`#-][^\n]*\n)*^[^\n]*:[ \t]*\n\n?```python\n.*?```\n?"
    r"(?:\n?^With [^\n]*the same[^\n]*\n(?:^[^\n]+\n)*)?",
    flags=re.DOTALL | re.MULTILINE,
)


def _without_examples(text: str) -> str:
    text = _EXAMPLES.sub("", _LED_EXAMPLE.sub("", text))
    return re.sub(r"\n{3,}", "\n\n", text)


@lru_cache(maxsize=4)
def coder_reference(articulated: bool, joint_examples: bool = False) -> str:
    """Every rule and signature without the example programs (the worked example is the Coder's);
    with ``joint_examples`` the articulation section keeps its own small programs (for an
    articulated request they show more of what matters than the worked example)."""
    if not (articulated and joint_examples):
        return _without_examples(full_reference(articulated))
    preamble, sections = _sections(full_reference(articulated))
    kept = [f"## {t}\n{b if 'rticulat' in t else _without_examples(b)}" for t, b in sections]
    return re.sub(r"\n{3,}", "\n\n", _without_examples(preamble) + "".join(kept))


prose_reference = coder_reference  # the older name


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
        elif "rticulat" in title:
            out.append(f"## {title}\n{_without_examples(body).strip()}")
        elif blocks := re.findall(r"```text\n(.*?)```", body, flags=re.DOTALL):
            out.append(f"## {title}\n" + "".join(blocks).strip())
        if title.startswith(_AFTER_SHAPES):
            out.append(SHAPES_BRIEF.strip())
    return "\n\n".join(out) + "\n"


# Articulation rules about writing joints that a reviewer of joint direction and pivot never needs.
_WRITER_ONLY = (
    "- Given a part name, `joint_name=`",
    "- **Every link needs",
    "- `towards`",
    "- Joints can be nested",
    "- Bounds, anchors and layouts see",
)


_PROFILE_SOLIDS = re.compile(r"\b(?:revolve|extrude|loft|sweep|hull|spline_points)\s*\(")


def uses_profile_solids(program: str) -> bool:
    return bool(_PROFILE_SOLIDS.search(program))


@lru_cache(maxsize=4)
def critic_reference(articulated: bool, profile_solids: bool = True) -> str:
    """The API summary less the articulation rules only a writer of joints applies, and less the
    shapes section when the reviewed program makes no profile solid (their signatures stay)."""
    text = api_summary(articulated)
    if not profile_solids:
        text = text.replace(SHAPES_BRIEF.strip() + "\n\n", "")
    bullets = re.split(r"(?m)^(?=- |\n)", text)
    return "".join(b for b in bullets if not b.startswith(_WRITER_ONLY))


@lru_cache(maxsize=1)
def worked_example() -> str:
    return _read("example") or ""


def reference_for(level: str, articulated: bool) -> str:
    """``full`` | ``coder`` (``prose``) | ``summary`` | ``critic`` | ``none``."""
    if level == "full":
        return full_reference(articulated)
    if level in ("coder", "prose"):
        return coder_reference(articulated)
    if level == "summary":
        return api_summary(articulated)
    if level == "critic":
        return critic_reference(articulated)
    return ""
