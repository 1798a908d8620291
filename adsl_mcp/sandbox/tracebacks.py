"""Where in the program a run failed: its frames, its line, its trimmed traceback.

The program is compiled as ``program.py``; every frame outside it (our
library, numpy) is hidden from the traceback an agent sees.
"""

from __future__ import annotations

import re
import traceback

__all__ = ["PROGRAM_FILE", "format_traceback", "library_of", "line_from_dump", "program_frames", "program_line",
           "user_frames"]  # fmt: skip

PROGRAM_FILE = "program.py"


def program_frames(exc: BaseException) -> list[traceback.FrameSummary]:
    return list(traceback.extract_tb(exc.__traceback__))


def user_frames(frames: list[traceback.FrameSummary]) -> list[traceback.FrameSummary]:
    return [f for f in frames if f.filename == PROGRAM_FILE]


def library_of(frame: traceback.FrameSummary) -> str:
    path = frame.filename.replace("\\", "/")
    for marker in ("/site-packages/", "/dist-packages/"):
        if marker in path:
            return path.split(marker, 1)[1].split("/", 1)[0]
    if "/adsl/" in path:
        return "adsl"
    return "the Python library"


def format_traceback(exc: BaseException, frames: list[traceback.FrameSummary] | None = None) -> str:
    frames = program_frames(exc) if frames is None else frames
    user = user_frames(frames)
    lines = ["Traceback (most recent call last):\n"]
    lines += traceback.StackSummary.from_list(user).format()
    if frames and frames[-1].filename != PROGRAM_FILE:
        hidden = len(frames) - (frames.index(user[-1]) + 1 if user else 0)
        lines.append(f"  [{hidden} frame(s) inside {library_of(frames[-1])} omitted]\n")
    lines += traceback.format_exception_only(type(exc), exc)
    return "".join(lines)


def program_line(frames: list[traceback.FrameSummary]) -> tuple[int | None, str | None]:
    user = user_frames(frames)
    if not user:
        return None, None
    return user[-1].lineno, (user[-1].line or "").strip() or None


_FAULT_LINE = re.compile(r'File "' + re.escape(PROGRAM_FILE) + r'", line (\d+)')


def line_from_dump(dump: str, source: str) -> tuple[int | None, str | None]:
    """Innermost program line in a faulthandler dump (first listed frame)."""
    match = _FAULT_LINE.search(dump)
    if not match:
        return None, None
    line = int(match.group(1))
    lines = source.splitlines()
    return line, (lines[line - 1].strip() if 0 < line <= len(lines) else None)
