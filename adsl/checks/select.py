"""Moved to :mod:`adsl.select` (render, checks and the server all use it); this name stays for older imports."""

from adsl.select import Node, PathIndex, SelectorError, match_path

__all__ = ["Node", "PathIndex", "SelectorError", "match_path"]
