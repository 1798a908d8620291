"""Exact search/replace edits on a program's text (``edit_program`` and the Coder's revisions)."""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping, Sequence
from typing import Any

from adsl_mcp.errors import UserError

__all__ = ["apply_edits"]


def apply_edits(source: str, edits: Sequence[Mapping[str, Any]]) -> str:
    """Apply exact ``{old, new}`` replacements in order; each ``old`` must match once, or
    ``count`` times when the edit has a ``count`` (n or ``"all"``; every match is replaced)."""
    if not edits:
        raise UserError("edits is empty: pass at least one {old, new} replacement")
    text = source
    for i, edit in enumerate(edits):
        old, new, count = edit["old"], edit["new"], edit.get("count")
        if count is None:
            _require_matches(text, old, i, 1, _occurrences(text, old))
            text = text.replace(old, new, 1)
            continue
        if not (count == "all" or (type(count) is int and count >= 1)):
            raise UserError(f'edits[{i}].count is {count!r}; pass a whole number of at least 1, or "all"')
        starts = _occurrences(text, old, overlapping=False)  # the matches str.replace replaces
        wanted = (len(starts) or 1) if count == "all" else count  # "all" still needs one match
        _require_matches(text, old, i, wanted, starts)
        text = text.replace(old, new)
    return text


def _require_matches(text: str, old: str, i: int, wanted: int, starts: list[int]) -> None:
    """Raise the UserError that says where ``edits[i].old`` matched when it is not ``wanted`` times."""
    count = len(starts)
    if count == wanted:
        return
    if count == 0:
        where = "does not occur in the program"
        fix = "copy the text exactly from get_program (whitespace and quotes matter)"
        near = near_miss(text, old)
        if near:
            fix = f"{fix}. {near}"
    else:
        lines = [text.count("\n", 0, at) + 1 for at in starts]
        shown = ", ".join(map(str, lines[:10])) + (", ..." if count > 10 else "")
        where = f"matches at lines {shown} of the program"
        if wanted == 1:
            fix = ('include more of the surrounding line(s) so it matches exactly once, or add "count": '
                   f'{count} (or "all") to that edit to replace every match')
        else:
            fix = f'set "count": {count} (or "all") to replace them all, or make `old` more specific'
    expected = "" if wanted == 1 else f", expected {wanted}"
    preview = old if len(old) <= 80 else old[:77] + "..."
    raise UserError(
        f"edits[{i}].old {where} (match count {count}{expected}): {preview!r}. "
        f"Nothing was stored; {fix}."
    )


def _occurrences(text: str, old: str, overlapping: bool = True) -> list[int]:
    """Start offsets of ``old`` in ``text``; overlapping ones count unless told not to
    ('==' is twice in '===', once without overlaps)."""
    starts, at = [], text.find(old)
    step = 1 if overlapping else max(len(old), 1)
    while at != -1:
        starts.append(at)
        at = text.find(old, at + step)
    return starts


MAX_NEAR_LINES = 3000  # longer programs are not searched for a near miss
MIN_SIMILARITY = 0.6  # below this, no passage is close enough to be the one meant


def near_miss(text: str, old: str) -> str | None:
    """The passage of ``text`` closest to ``old`` and how the two differ, or None when none is close.

    Windows of as many lines as ``old`` are compared with it; within the best
    window the aligned span is the passage. The difference is named when it
    is whitespace, quotes or numbers, and otherwise shown as the first edits.
    """
    lines = text.splitlines(keepends=True)
    if not old.strip() or len(lines) > MAX_NEAR_LINES:
        return None
    span = old.count("\n") + 1
    grams = _trigrams(old)
    best = None  # (similarity, line number, passage)
    for first in range(max(1, len(lines) - span + 1)):
        window = "".join(lines[first:first + span])
        if len(grams & _trigrams(window)) < MIN_SIMILARITY / 2 * len(grams):  # cheap: most windows share little
            continue
        matcher = difflib.SequenceMatcher(None, window, old, autojunk=False)
        blocks = [b for b in matcher.get_matching_blocks() if b.size]
        if not blocks:
            continue
        # the aligned span, stretched over the ends of ``old`` that did not match (a changed first character)
        start = max(0, blocks[0].a - blocks[0].b)
        end = min(len(window), blocks[-1].a + blocks[-1].size + len(old) - blocks[-1].b - blocks[-1].size)
        passage = window[start:end]
        score = difflib.SequenceMatcher(None, passage, old, autojunk=False).ratio()
        if best is None or score > best[0]:
            best = (score, first + 1 + window.count("\n", 0, window.find(passage)), passage)
    if best is None or best[0] < MIN_SIMILARITY:
        return None
    _, line, passage = best
    return f"The closest passage, at line {line}, is {_show(passage)}; {differences(old, passage)}"


def differences(old: str, passage: str) -> str:
    """How ``old`` differs from the program's ``passage``, in words an agent can act on."""
    if _squash(old) == _squash(passage):
        return f"it differs only in whitespace: {_first_edit(old, passage, 2)}"
    if old.replace("'", '"') == passage.replace("'", '"'):
        quote = "double" if '"' in passage else "single"
        return f"it differs only in quotes: the program uses {quote} quotes there"
    numbers_old, numbers_new = _NUMBER.findall(old), _NUMBER.findall(passage)
    if _NUMBER.sub("#", old) == _NUMBER.sub("#", passage) and len(numbers_old) == len(numbers_new):
        changed = [f"{a} in yours is {b} in the program" for a, b in zip(numbers_old, numbers_new, strict=True) if a != b]
        return "it differs in a number: " + "; ".join(changed[:3])
    return f"it differs here: {_first_edit(old, passage, 3)}"


_NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|(?<![\w.])[-+]?\.\d+(?:[eE][-+]?\d+)?")


def _trigrams(text: str) -> set[str]:
    return {text[i:i + 3] for i in range(len(text) - 2)} or {text}


def _squash(text: str) -> str:
    return re.sub(r"\s+", "", text)


def _first_edit(old: str, passage: str, limit: int = 1) -> str:
    """The first stretches where ``old`` and ``passage`` differ, in words."""
    ops = [op for op in difflib.SequenceMatcher(None, old, passage, autojunk=False).get_opcodes() if op[0] != "equal"]
    words = []
    for tag, i1, i2, j1, j2 in ops[:limit]:
        near = _show(passage[max(0, j1 - 12):j2 + 12].strip("\n"), 40)
        if tag == "delete":
            words.append(f"yours has an extra {_show(old[i1:i2])} near {near}")
        elif tag == "insert":
            words.append(f"the program has {_show(passage[j1:j2])} that yours lacks near {near}")
        else:
            words.append(f"yours {_show(old[i1:i2])} is {_show(passage[j1:j2])} in the program")
    more = f"; and {len(ops) - limit} more" if len(ops) > limit else ""
    return "; ".join(words) + more


def _show(text: str, limit: int = 120) -> str:
    return repr(text if len(text) <= limit else text[: limit - 3] + "...")
