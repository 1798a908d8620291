"""Text from a run, made inert before it reaches a terminal.

A program's output, its exception text and its part names are the
program's to choose; printed raw, escape sequences in them would set the
terminal's title, move its cursor or write the clipboard (OSC 52). The CLI
writes through :class:`InertStream`, which shows every C0/C1 control
character except tab, newline and carriage return as ``\\xNN``.
"""

from __future__ import annotations

import re
from typing import Any, TextIO

__all__ = ["InertStream", "inert"]

_CONTROL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]")


def inert(text: str) -> str:
    """``text`` with control characters (but tab, newline, carriage return) written as ``\\xNN``."""
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", text)


class InertStream:
    """A text stream that writes :func:`inert` text to ``stream``; everything else is the stream's."""

    def __init__(self, stream: TextIO):
        self._stream = stream

    def write(self, text: str) -> int:
        self._stream.write(inert(text))
        return len(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)
