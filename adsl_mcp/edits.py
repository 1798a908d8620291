"""Exact search/replace edits on a program's text (``edit_program`` and the Coder's revisions)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from adsl_mcp.exceptions import UserError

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
