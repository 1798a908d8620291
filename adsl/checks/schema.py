"""The constraint vocabulary: the discriminated union of every kind, parsing and its errors.

One pydantic model per ``kind`` (:mod:`.relation_kinds`, :mod:`.joint_kinds`,
:mod:`.physics_kinds`, built from :mod:`.constraint_fields`); :data:`Constraint`
is the union the Planner emits and :func:`parse_constraint` validates. The
JSON shapes follow ``CONSTRAINTS.md``; fields marked *extension* are optional
extras this checker accepts on top of that contract. Verdicts and reports
(:mod:`.verdicts`) are re-exported here for existing users.
"""

from __future__ import annotations

import difflib
from typing import Annotated, Any, Union

from pydantic import Field, TypeAdapter, ValidationError

from adsl.checks.constraint_fields import Severity, _Base, anchor_fractions
from adsl.checks.joint_kinds import Attached, Joint, JointClearance, JointMotion, Swing
from adsl.checks.physics_kinds import PHYSICS_KINDS, SimContains, SimJoint, SimStands
from adsl.checks.relation_kinds import (
    Above,
    Aligned,
    Behind,
    Below,
    Connected,
    Contact,
    Count,
    EvenlySpaced,
    Exists,
    Facing,
    Grounded,
    InFrontOf,
    Inside,
    LeftOf,
    NoOverlap,
    RightOf,
    Size,
    Stable,
    SupportedBy,
    Symmetric,
    Varies,
)
from adsl.checks.verdicts import Report, Verdict

__all__ = [
    "KINDS",
    "PHYSICS_KINDS",
    "Constraint",
    "ConstraintAdapter",
    "Report",
    "Severity",
    "Verdict",
    "anchor_fractions",
    "constraint_schema",
    "parse_constraint",
]

_MODELS = (
    Exists, Count, Contact, SupportedBy, Above, Below, LeftOf, RightOf, InFrontOf, Behind,
    Aligned, Inside, NoOverlap, Connected, Grounded, Stable, Symmetric, Size, EvenlySpaced,
    Joint, JointMotion, JointClearance, Attached, Swing, Facing, Varies, SimStands, SimJoint, SimContains,
)  # fmt: skip
KINDS: tuple[str, ...] = tuple(m.model_fields["kind"].annotation.__args__[0] for m in _MODELS)

Constraint = Annotated[Union[_MODELS], Field(discriminator="kind")]  # type: ignore[valid-type]  # noqa: UP007
ConstraintAdapter: TypeAdapter = TypeAdapter(Constraint)


def parse_constraint(obj: Any):
    """Validate one constraint (a dict, JSON text or model) into its model.

    Raises
    ------
    ValueError
        With every problem named by field, and a "did you mean" for a
        misspelt ``kind``.
    """
    if isinstance(obj, _Base):
        return obj
    try:
        if isinstance(obj, (str, bytes)):
            return ConstraintAdapter.validate_json(obj)
        return ConstraintAdapter.validate_python(obj)
    except ValidationError as exc:
        raise ValueError(describe_validation_error(obj, exc)) from None


# words agents reach for that are not kinds -> the kinds that express them
KIND_SYNONYMS = {
    "on_top_of": ["supported_by", "above"], "on_top": ["supported_by", "above"], "on": ["supported_by", "above"],
    "rests_on": ["supported_by"], "under": ["below"], "beneath": ["below"], "touching": ["contact"],
    "touches": ["contact"], "adjacent": ["contact"], "in_front": ["in_front_of"], "front_of": ["in_front_of"],
    "within": ["inside"], "contains": ["inside"], "no_collision": ["no_overlap"], "collision": ["no_overlap"],
    "floating": ["connected"], "on_ground": ["grounded"], "on_floor": ["grounded"], "hinge": ["joint"],
    "hangs_from": ["supported_by"], "hanging": ["supported_by"], "faces": ["facing"], "orientation": ["facing"],
    "variety": ["varies"], "varied": ["varies"], "rotation": ["swing"], "rotates": ["swing"], "opens": ["swing"],
}  # fmt: skip


# everyday words for a direction or joint type -> the value the schema takes
VALUE_SYNONYMS = {
    "up": "+z", "down": "-z", "right": "+x", "left": "-x", "back": "+y", "backward": "+y",
    "front": "-y", "forward": "-y", "hinge": "revolute", "rotary": "revolute", "slider": "prismatic",
    "sliding": "prismatic", "linear": "prismatic", "rigid": "fixed",
}  # fmt: skip


def describe_validation_error(obj: Any, exc: ValidationError) -> str:
    """A short, agent-readable account of a pydantic error for one constraint."""
    kind = obj.get("kind") if isinstance(obj, dict) else None
    if isinstance(obj, dict) and "kind" not in obj:
        return f"invalid constraint: missing field 'kind'; kinds are {', '.join(KINDS)}"
    problems = []
    for err in exc.errors(include_url=False):
        where = ".".join(str(p) for p in err["loc"] if p != kind) or "constraint"
        if err["type"] == "union_tag_invalid" or (err["type"] == "union_tag_not_found"):
            close = KIND_SYNONYMS.get(str(kind).lower()) or difflib.get_close_matches(str(kind), KINDS, n=2, cutoff=0.5)
            hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
            problems.append(f"kind {kind!r} is not a known kind{hint}; kinds are {', '.join(KINDS)}")
            continue
        if err["type"] == "extra_forbidden":
            model = _model_of(kind)
            fields = sorted(model.model_fields) if model else []
            close = difflib.get_close_matches(str(err["loc"][-1]), fields, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            problems.append(f"{where}: unknown field{hint}; {kind} takes {', '.join(fields)}")
            continue
        msg = err["msg"].removeprefix("Value error, ")
        whole = where == "constraint" or err["type"] == "missing"
        got = "" if whole else f", got {err['input']!r}"
        word = err["input"].strip().lower() if isinstance(err.get("input"), str) else None
        if err["type"] == "literal_error" and word in VALUE_SYNONYMS:
            got += f" (for {err['input']!r} write {VALUE_SYNONYMS[word]!r})"
        if err["type"] == "string_too_short" and where in ("part", "a", "b"):
            got += " (write '.' for the whole asset, '**' for every part)"
        problems.append(f"{where}: {msg}{got}")
    label = f"{kind} constraint" if kind else "constraint"
    return f"invalid {label}: " + "; ".join(problems)


def _model_of(kind: Any):
    for m in _MODELS:
        if m.model_fields["kind"].annotation.__args__[0] == kind:
            return m
    return None


def constraint_schema() -> dict:
    """JSON schema of one constraint (a ``oneOf`` over kinds, tagged by ``kind``)."""
    return ConstraintAdapter.json_schema()
