"""Constraint checks on evaluated scenes: the Critic's 3D eyes.

>>> report = check_constraints(scene, [{"kind": "contact", "a": "leg_*", "b": "top"}])
>>> report.passed, report.summary

Every constraint yields one :class:`Verdict` (measured and expected values in
scene units, the parts involved, a message and an operator-level hint).
Malformed constraints become failed verdicts of kind ``"invalid"`` naming the
bad field; :func:`parse_constraint` raises ``ValueError`` instead for callers
that want to validate first. Semantics of every kind: ``docs/constraints.md``.
"""

from adsl.checks.run import check_constraints, default_checks
from adsl.checks.schema import (
    KINDS,
    Constraint,
    ConstraintAdapter,
    Report,
    Verdict,
    constraint_schema,
    parse_constraint,
)
from adsl.select import SelectorError

__all__ = [
    "KINDS",
    "Constraint",
    "ConstraintAdapter",
    "Report",
    "SelectorError",
    "Verdict",
    "check_constraints",
    "constraint_schema",
    "default_checks",
    "parse_constraint",
]
