"""Path selectors: ``table/leg_*``, ``*/handle``, ``books/**``.

A selector is split on ``/``; each segment is a case-sensitive glob
(``*``, ``?``, ``[abc]``) matching one path segment, and ``**`` matches any
number of segments (zero included). Selectors match *node* paths: leaf parts
and every container above them. A container stands for the union of its
leaves, and ``.`` (or the root asset's label alone) for the whole asset.
"""

from __future__ import annotations

import difflib
import fnmatch
import re
from dataclasses import dataclass
from fnmatch import fnmatchcase
from functools import lru_cache

from adsl.errors import SelectorError

__all__ = ["Node", "PathIndex", "SelectorError", "match_path", "matching_paths"]


@dataclass(frozen=True)
class Node:
    """One matched node: its path and the indices of its leaf parts."""

    path: str
    leaves: tuple[int, ...]


MAX_SELECTOR_CHARS = 500
MAX_SELECTOR_SEGMENTS = 64
MAX_DEEP_SEGMENTS = 8  # '**' in one selector; matching is polynomial, this keeps it small


@lru_cache(maxsize=4096)
def _segments(selector: str) -> tuple[str, ...]:
    if len(selector) > MAX_SELECTOR_CHARS:
        raise SelectorError(
            selector[:60] + "...",
            f"selector is {len(selector)} characters, over the limit of "
            f"{MAX_SELECTOR_CHARS}; name a shorter path or use '**'",
            [],
        )
    parts = [s for s in selector.strip().strip("/").split("/") if s]
    while len(parts) > 1 and parts[0] == ".":  # './leg_1' is 'leg_1'
        parts.pop(0)
    # Consecutive '**' mean the same as one.
    out: list[str] = []
    for s in parts:
        if not (s == "**" and out and out[-1] == "**"):
            out.append(s)
    deep = out.count("**")
    if len(out) > MAX_SELECTOR_SEGMENTS or deep > MAX_DEEP_SEGMENTS:
        raise SelectorError(
            selector,
            f"selector {selector!r} has {len(out)} segments ({deep} of them '**'); "
            f"at most {MAX_SELECTOR_SEGMENTS} segments and {MAX_DEEP_SEGMENTS} '**' are "
            "accepted: one '**' already spans any depth",
            [],
        )
    return tuple(out)


def match_path(selector: str, path: str) -> bool:
    """True when ``selector`` matches the node path ``path``."""
    pattern = _segments(selector)
    state = _start(pattern)
    for seg in path.split("/"):
        state = _step(pattern, state, seg)
        if not state:
            return False
    return len(pattern) in state


@lru_cache(maxsize=4096)
def _glob(segment: str):
    """A compiled matcher for one segment (plain names skip the regex)."""
    if not any(ch in segment for ch in "*?["):
        return segment.__eq__
    return re.compile(fnmatch.translate(segment)).match


# Matching runs the selector as a small automaton: a state is the set of how
# many pattern segments the path read so far can have used up. Each path
# segment costs O(pattern length), so no selector can make it exponential,
# and PathIndex steps every node from its parent's state.
def _close(pattern: tuple[str, ...], state: set[int]) -> frozenset[int]:
    """Add the positions reached by letting each '**' match nothing."""
    todo = list(state)
    while todo:
        i = todo.pop()
        if i < len(pattern) and pattern[i] == "**" and i + 1 not in state:
            state.add(i + 1)
            todo.append(i + 1)
    return frozenset(state)


def _start(pattern: tuple[str, ...]) -> frozenset[int]:
    return _close(pattern, {0})


def _step(pattern: tuple[str, ...], state: frozenset[int], seg: str) -> frozenset[int]:
    nxt = set()
    for i in state:
        if i == len(pattern):
            continue
        if pattern[i] == "**":
            nxt.add(i)  # '**' takes this segment and may take more
        elif _glob(pattern[i])(seg):
            nxt.add(i + 1)
    return _close(pattern, nxt)


def matching_paths(selector: str, paths: list[str]) -> list[str]:
    """The node ``paths`` that ``selector`` matches; every parent must be listed before its children."""
    return _matching(_segments(selector), paths)


def _matching(pattern: tuple[str, ...], paths: list[str]) -> list[str]:
    """The node ``paths`` (every parent listed before its children) that ``pattern`` matches."""
    states: dict[str, frozenset[int]] = {}
    start, done, hits = _start(pattern), len(pattern), []
    for path in paths:
        parent, _, seg = path.rpartition("/")
        before = states.get(parent, start) if parent else start
        states[path] = state = _step(pattern, before, seg) if before else before
        if done in state:
            hits.append(path)
    return hits


class PathIndex:
    """Node paths of a scene and the leaf parts under each."""

    def __init__(self, part_paths: list[str], label: str = ""):
        self.label = label
        self.part_paths = list(part_paths)
        leaves: dict[str, list[int]] = {}
        for i, path in enumerate(self.part_paths):
            segs = path.split("/")
            for k in range(1, len(segs) + 1):
                leaves.setdefault("/".join(segs[:k]), []).append(i)
        self.leaves = {p: tuple(v) for p, v in leaves.items()}
        self._cache: dict[str, list[Node]] = {}

    @property
    def node_paths(self) -> list[str]:
        return list(self.leaves)

    def select(self, selector: str) -> list[Node]:
        """The innermost nodes matching ``selector``, in scene order.

        When both a container and something inside it match (``**`` matches
        everything), only the inner one is kept, so ``**`` means "every leaf
        part" and pairs never compare a container with its own content.

        Raises
        ------
        SelectorError
            When nothing matches; the message names the closest paths.
        """
        if selector in self._cache:
            return self._cache[selector]
        segs = _segments(selector)
        if not segs:
            raise SelectorError(selector, "empty selector: name a part path such as 'leg_1', '**' for every "
                                "part, or '.' for the whole asset", [])  # fmt: skip
        hits = _matching(segs, list(self.leaves))
        if not hits and self.part_paths and self._is_root(segs):
            # '.' or the root's own label: the whole asset as one node
            root = [Node(self.label or ".", tuple(range(len(self.part_paths))))]
            self._cache[selector] = root
            return root
        if not hits and len(segs) > 1 and self.label and fnmatchcase(self.label.lower(), segs[0].lower()):
            # Agents often prefix the root asset's own label ("table/leg_1"),
            # which is not a path segment: accept that spelling too.
            hits = _matching(segs[1:], list(self.leaves))
        if not hits:
            closest = self.closest(selector)
            shown = ", ".join(closest) if closest else "(the scene has no parts)"
            raise SelectorError(selector, f"selector {selector!r} matches no part; closest paths: {shown}", closest)
        ancestors = {"/".join(p.split("/")[:k]) for p in hits for k in range(1, p.count("/") + 1)}
        inner = [p for p in hits if p not in ancestors]
        nodes = [Node(p, self.leaves[p]) for p in inner]
        self._cache[selector] = nodes
        return nodes

    def _is_root(self, segs: tuple[str, ...]) -> bool:
        if segs == (".",):
            return True
        return len(segs) == 1 and bool(self.label) and segs[0].lower() == self.label.lower()

    def closest(self, selector: str, n: int = 5) -> list[str]:
        """Existing node paths that look most like ``selector``."""
        paths = list(self.leaves)
        plain = selector.replace("*", "").replace("?", "")
        close = difflib.get_close_matches(plain, paths, n=n, cutoff=0.3)
        if len(close) < n:
            # Also compare last segments, so 'legg_1' finds 'table/legs/leg_1'.
            tail = plain.rsplit("/", 1)[-1]
            by_name = {p.rsplit("/", 1)[-1]: p for p in paths}
            for name in difflib.get_close_matches(tail, list(by_name), n=n, cutoff=0.5):
                if by_name[name] not in close:
                    close.append(by_name[name])
        return close[:n] if close else paths[:n]
