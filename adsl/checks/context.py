"""What every kind's checker gets: the scene geometry, the tolerance and the
constraint, plus small helpers to select parts and build verdicts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from adsl.checks.geometry import Geometry
from adsl.checks.hints import fmt
from adsl.checks.verdicts import Verdict
from adsl.select import Node, SelectorError

__all__ = ["MAX_LISTED", "Context"]

DEEP_OVERLAP = 0.10  # overlap above this fraction of the smaller part is always a failure
MAX_LISTED = 8  # parts named in one message before "... and N more"
# kinds whose failures compare a length with the tolerance: their messages state it
LENGTH_KINDS = frozenset({"contact", "supported_by", "above", "below", "left_of", "right_of", "in_front_of",
                          "behind", "aligned", "inside", "symmetric", "size", "evenly_spaced", "grounded",
                          "attached", "connected"})  # fmt: skip


@dataclass
class Context:
    geo: Geometry
    constraint: object
    tol: float

    @classmethod
    def of(cls, geo: Geometry, constraint) -> Context:
        tol = getattr(constraint, "tol", None)
        return cls(geo, constraint, float(tol) if tol else geo.tol)

    # -- selection ------------------------------------------------------
    def nodes(self, selector: str, solid: bool = True) -> list[Node]:
        """Matched nodes; with ``solid``, only their valid (finite, non-empty)
        leaves, so degenerate parts never poison a measurement."""
        nodes = self.geo.index.select(selector)
        if not solid or self.geo.valid.all():
            return nodes
        valid = self.geo.valid
        kept = [Node(n.path, tuple(i for i in n.leaves if valid[i])) for n in nodes]
        kept = [n for n in kept if n.leaves]
        if not kept:
            raise SelectorError(
                selector,
                f"selector {selector!r} matches only degenerate parts ({', '.join(n.path for n in nodes)}): "
                "no finite geometry to measure",
                [],
            )
        return kept

    def leaves(self, selector: str) -> list[int]:
        out: list[int] = []
        for node in self.nodes(selector):
            out.extend(node.leaves)
        return sorted(set(out))

    def path(self, i: int) -> str:
        return self.geo.scene.parts[i].path

    def box(self, leaves) -> np.ndarray:
        return self.geo.union_bounds(list(leaves))

    def deviation(self, leaves) -> float:
        return float(self.geo.deviation[list(leaves)].max(initial=0.0))

    def f(self, x: float) -> str:
        """Format a length at this tolerance."""
        return fmt(x, self.tol)

    # -- verdicts -------------------------------------------------------
    def verdict(
        self,
        passed: bool,
        message: str,
        *,
        measured=None,
        expected: str | None = None,
        parts: list[str] | None = None,
        hint: str | None = None,
        note: str | None = None,
        fix: str | None = None,
    ) -> Verdict:
        c = self.constraint
        if not passed and measured is not None and getattr(c, "kind", None) in LENGTH_KINDS and "tol " not in message:
            tol_note = f"tol {self.f(self.tol)}"
            body = message.rstrip(".")
            message = body[:-1] + f"; {tol_note})." if body.endswith(")") else body + f" ({tol_note})."
        if isinstance(measured, (np.floating, np.integer)):
            measured = measured.item()
        if isinstance(measured, float) and np.isfinite(measured):
            measured = float(f"{measured:.10g}")  # drop float noise: 0.020000000000000018
        return Verdict(
            id=getattr(c, "id", None),
            kind=getattr(c, "kind", "invalid"),
            passed=bool(passed),
            severity=getattr(c, "severity", "error"),
            measured=measured,
            expected=expected,
            parts=list(dict.fromkeys(parts or [])),
            message=message,
            hint=note if passed else hint,  # a pass keeps only a note (e.g. "this check cannot fail")
            fix=None if passed else (fix if fix is not None else getattr(hint, "fix", None)),
        )


def listing(paths: list[str], limit: int = MAX_LISTED) -> str:
    """``a, b, c ... and 4 more``."""
    shown = ", ".join(paths[:limit])
    return shown + (f" ... and {len(paths) - limit} more" if len(paths) > limit else "")
