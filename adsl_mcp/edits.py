"""Exact search/replace edits on a program's text (``edit_program`` and the Coder's revisions)."""

from __future__ import annotations

import difflib
import heapq
import re
from collections.abc import Mapping, Sequence
from typing import Any

from adsl_mcp.errors import UserError

__all__ = ["apply_edits"]


MAX_RESULT_CHARS = 200_000  # the server's default max_source_chars; callers pass their own


def apply_edits(source: str, edits: Sequence[Mapping[str, Any]], *, max_chars: int = MAX_RESULT_CHARS) -> str:
    """Apply exact ``{old, new}`` replacements in order; each ``old`` must match once, or
    ``count`` times when the edit has a ``count`` (n or ``"all"``; every match is replaced).

    The size of each result is worked out before it is built, so an edit that
    would grow the program past ``max_chars`` costs nothing but its refusal.
    """
    if not edits:
        raise UserError("edits is empty: pass at least one {old, new} replacement")
    text = source
    for i, edit in enumerate(edits):
        old, new, count = edit["old"], edit["new"], edit.get("count")
        if count is None:
            _require_matches(text, old, i, 1, _occurrences(text, old))
            _require_size(text, old, new, 1, i, max_chars)
            text = text.replace(old, new, 1)
            continue
        if not (count == "all" or (type(count) is int and count >= 1)):
            raise UserError(f'edits[{i}].count is {count!r}; pass a whole number of at least 1, or "all"')
        starts = _occurrences(text, old, overlapping=False)  # the matches str.replace replaces
        wanted = (len(starts) or 1) if count == "all" else count  # "all" still needs one match
        _require_matches(text, old, i, wanted, starts)
        _require_size(text, old, new, len(starts), i, max_chars)
        text = text.replace(old, new)
    return text


def _require_size(text: str, old: str, new: str, matches: int, i: int, max_chars: int) -> None:
    size = len(text) + matches * (len(new) - len(old))
    if size > max_chars:
        raise UserError(
            f"edits[{i}] would make the program {size} characters ({matches} match(es) of a {len(old)}-character "
            f"`old` replaced by a {len(new)}-character `new`), over the limit of {max_chars}. Nothing was stored; "
            "use a loop or a helper function instead of repeating text."
        )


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
        elif len(old) > MAX_NEAR_OLD:
            fix = f"{fix}; an `old` of a line or two is easier to copy exactly"
    else:
        lines = [text.count("\n", 0, at) + 1 for at in starts]
        shown = ", ".join(map(str, lines[:10])) + (", ..." if count > 10 else "")
        where = f"matches at lines {shown} of the program"
        if wanted == 1:
            fix = (
                'include more of the surrounding line(s) so it matches exactly once, or add "count": '
                f'{count} (or "all") to that edit to replace every match'
            )
        else:
            fix = f'set "count": {count} (or "all") to replace them all, or make `old` more specific'
    expected = "" if wanted == 1 else f", expected {wanted}"
    preview = old if len(old) <= 80 else old[:77] + "..."
    raise UserError(f"edits[{i}].old {where} (match count {count}{expected}): {preview!r}. Nothing was stored; {fix}.")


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
MAX_NEAR_OLD = 600  # characters of `old`; difflib's alignment grows about as its cube
NEAR_SCAN_CHARS = 2_000_000  # characters of windows the cheap trigram pass reads at most
NEAR_ALIGNED = 3  # windows aligned with difflib: the ones sharing the most trigrams with `old`
MIN_SIMILARITY = 0.6  # below this, no passage is close enough to be the one meant


def near_miss(text: str, old: str) -> str | None:
    """The passage of ``text`` closest to ``old`` and how the two differ, or None when none is close.

    Windows of as many lines as ``old`` are ranked by the trigrams they share
    with it; only the best few are aligned with difflib, and the aligned span
    of the best is the passage. The difference is named when it is whitespace,
    quotes or numbers, and otherwise shown as the first edits. The work is
    bounded (``MAX_NEAR_OLD``, ``NEAR_SCAN_CHARS``, ``NEAR_ALIGNED``) because
    this runs on the server for any text a client sends.
    """
    lines = text.splitlines(keepends=True)
    if not old.strip() or len(lines) > MAX_NEAR_LINES or len(old) > MAX_NEAR_OLD:
        return None
    span = old.count("\n") + 1
    grams = _trigrams(old)
    ranked, scanned = [], 0  # (shared trigrams, first line, window)
    for first in range(max(1, len(lines) - span + 1)):
        window = "".join(lines[first : first + span])
        scanned += len(window)
        if scanned > NEAR_SCAN_CHARS:
            break
        shared = len(grams & _trigrams(window))
        if shared >= MIN_SIMILARITY / 2 * len(grams):  # cheap: most windows share little
            ranked.append((shared, -first, window))
    best = None  # (similarity, line number, passage)
    for _, first, window in heapq.nlargest(NEAR_ALIGNED, ranked):
        first = -first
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
        changed = [
            f"{a} in yours is {b} in the program" for a, b in zip(numbers_old, numbers_new, strict=True) if a != b
        ]
        return "it differs in a number: " + "; ".join(changed[:3])
    return f"it differs here: {_first_edit(old, passage, 3)}"


_NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|(?<![\w.])[-+]?\.\d+(?:[eE][-+]?\d+)?")


def _trigrams(text: str) -> set[str]:
    return {text[i : i + 3] for i in range(len(text) - 2)} or {text}


def _squash(text: str) -> str:
    return re.sub(r"\s+", "", text)


def _first_edit(old: str, passage: str, limit: int = 1) -> str:
    """The first stretches where ``old`` and ``passage`` differ, in words."""
    ops = [op for op in difflib.SequenceMatcher(None, old, passage, autojunk=False).get_opcodes() if op[0] != "equal"]
    words = []
    for tag, i1, i2, j1, j2 in ops[:limit]:
        near = _show(passage[max(0, j1 - 12) : j2 + 12].strip("\n"), 40)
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
