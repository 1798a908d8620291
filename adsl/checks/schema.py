"""The constraint vocabulary as pydantic models, plus verdicts and reports.

One model per ``kind``; :data:`Constraint` is the discriminated union the
Planner emits and :func:`parse_constraint` validates. The JSON shapes follow
``CONSTRAINTS.md``; fields marked *extension* are optional extras this checker
accepts on top of that contract.
"""

from __future__ import annotations

import difflib
import math
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    TypeAdapter,
    ValidationError,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from adsl.choices import AXIS_NAMES, JointType, SignedAxis

__all__ = [
    "KINDS",
    "Constraint",
    "ConstraintAdapter",
    "Report",
    "Severity",
    "Verdict",
    "constraint_schema",
    "parse_constraint",
]

Severity = Literal["error", "warning"]
SIGNED_AXES = AXIS_NAMES


def _signed_axis(value: Any) -> Any:
    """Accept ``x``/``+X``/`` -z `` and return the canonical signed name."""
    if isinstance(value, str):
        v = value.strip().lower()
        return "+" + v if v in ("x", "y", "z") else v
    return value


def _unsigned_axis(value: Any) -> Any:
    """Accept ``x``, ``+x`` or ``-x`` (the sign is meaningless here) as ``x``."""
    if isinstance(value, str):
        return value.strip().lower().lstrip("+-")
    return value


SignedAxis = Annotated[
    SignedAxis,
    BeforeValidator(_signed_axis),
    WithJsonSchema({"type": "string", "enum": [*SIGNED_AXES, "x", "y", "z"],
                    "description": "signed axis; bare 'x' means '+x'"}),
]  # fmt: skip
Axis = Annotated[Literal["x", "y", "z"], BeforeValidator(_unsigned_axis)]


def _joint_axis(value: Any) -> Any:
    """Keep a bare ``z`` bare (a line, either sense); normalise the spelling only."""
    return value.strip().lower() if isinstance(value, str) else value


JointAxis = Annotated[
    Literal["+x", "-x", "+y", "-y", "+z", "-z", "x", "y", "z"],
    BeforeValidator(_joint_axis),
    WithJsonSchema({"type": "string", "enum": [*SIGNED_AXES, "x", "y", "z"],
                    "description": "'+z' is strict; a bare 'z' accepts either sense of the line"}),
]  # fmt: skip


def _axes_list(value: Any) -> Any:
    """Accept ``"xz"`` (as align_centers does) besides ``["x", "z"]``."""
    if isinstance(value, str):
        return [c for c in value.lower() if c in "xyz"] or [value]
    return value


_PLANE_NORMALS = {"yz": "x", "zy": "x", "xz": "y", "zx": "y", "xy": "z", "yx": "z"}


def _plane_normal(value: Any) -> Any:
    """A plane named by the two axes it spans (``"yz"``) means its normal (``"x"``)."""
    if isinstance(value, str):
        return _PLANE_NORMALS.get(value.strip().lower(), value)
    return value
Selector = Annotated[str, Field(min_length=1, description="path selector: 'table/leg_*', '**/handle'; "
                                                      "'.' or the root's label is the whole asset")]
Length = Annotated[float, Field(allow_inf_nan=False)]


def anchor_fractions(anchor: str) -> tuple[float, float, float]:
    """Box fractions of an anchor name (``top_left`` -> (0, 0.5, 1)): the DSL's own
    grammar and messages, so constraints accept exactly what ``shape_anchor`` does.

    Raises ``ValueError`` naming the bad token.
    """
    from adsl.bounds import anchor_fractions as dsl_anchor_fractions

    try:
        f = dsl_anchor_fractions(anchor, func="constraint", name="anchor")
    except ValueError as exc:  # drop the DSL's "function:" prefix; the field is named already
        raise ValueError(str(exc).split(": ", 1)[-1]) from None
    return (float(f[0]), float(f[1]), float(f[2]))


class _Base(BaseModel):
    """Fields every kind carries."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str | None = Field(None, description="echoed in the verdict")
    tol: Length | None = Field(
        None, gt=0, description="length tolerance (scene units); default 0.1% of the asset diagonal"
    )
    severity: Severity = Field("error", description="extension: 'warning' never fails the report")
    description: str | None = Field(None, description="extension: free text, ignored by the checker")


class _Pair(_Base):
    a: Selector
    b: Selector


class Exists(_Base):
    """The selector matches at least one part."""

    kind: Literal["exists"]
    part: Selector


class Count(_Base):
    """The number of matched parts is ``n`` (or within ``[min, max]``)."""

    kind: Literal["count"]
    part: Selector
    n: int | None = Field(None, ge=0)
    min: int | None = Field(None, ge=0)
    max: int | None = Field(None, ge=0)

    @model_validator(mode="after")
    def _needs_a_bound(self) -> Count:
        if self.n is None and self.min is None and self.max is None:
            raise ValueError("count needs 'n' or 'min'/'max'")
        if self.n is not None and (self.min is not None or self.max is not None):
            raise ValueError("count takes either 'n' or 'min'/'max', not both")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"count: min ({self.min}) is greater than max ({self.max})")
        return self


class Contact(_Pair):
    """Every match of ``a`` touches ``b`` without interpenetrating."""

    kind: Literal["contact"]


class SupportedBy(_Pair):
    """Every match of ``a`` rests on the surface of ``b`` under it along ``axis`` (a drawer on its bay's floor);
    ``'-z'``: ``a`` hangs from ``b``."""

    kind: Literal["supported_by"]
    axis: SignedAxis = "+z"


class _Directional(_Pair):
    gap_min: Length | None = None
    gap_max: Length | None = None

    @model_validator(mode="after")
    def _gap_order(self):
        if self.gap_min is not None and self.gap_max is not None and self.gap_min > self.gap_max:
            raise ValueError(f"gap_min ({self.gap_min}) is greater than gap_max ({self.gap_max})")
        return self


class Above(_Directional):
    kind: Literal["above"]


class Below(_Directional):
    kind: Literal["below"]


class LeftOf(_Directional):
    kind: Literal["left_of"]


class RightOf(_Directional):
    kind: Literal["right_of"]


class InFrontOf(_Directional):
    kind: Literal["in_front_of"]


class Behind(_Directional):
    kind: Literal["behind"]


class Aligned(_Pair):
    """The anchor of ``a`` equals that of ``b`` on each listed axis."""

    kind: Literal["aligned"]
    axes: Annotated[list[Axis], BeforeValidator(_axes_list)] = Field(min_length=1)
    anchor: str = "center"
    target_anchor: str | None = Field(None, description="extension: b's anchor (default: anchor)")

    @field_validator("anchor", "target_anchor")
    @classmethod
    def _anchor_grammar(cls, v):
        if v is not None:
            anchor_fractions(v)
        return v


class Inside(_Pair):
    """``a`` lies within the region ``b`` encloses: its convex hull (a drawer in its bay, a book on a shelf,
    a bulb in its shade), within tol; a skin on ``b``'s outer surface is not inside."""

    kind: Literal["inside"]
    mode: Literal["hull", "box"] = Field("hull", description="'box': within b's bounding box instead")


class NoOverlap(_Base):
    """No two distinct matched parts interpenetrate by more than ``max_volume``."""

    kind: Literal["no_overlap"]
    a: Selector = "**"
    b: Selector = "**"
    max_volume: Length | None = Field(None, ge=0)


class Connected(_Base):
    """The matched parts form one piece among themselves: their own contacts join them all (parts outside
    the selector do not bridge them; with ``ground``, the floor does)."""

    kind: Literal["connected"]
    part: Selector = "**"
    ground: bool = Field(True, description="extension: parts resting on z = 0 are joined by the floor")


class Grounded(_Base):
    """The lowest point is at ``z``."""

    kind: Literal["grounded"]
    part: Selector | None = None
    z: Length = 0.0


class Stable(_Base):
    """The centre of mass projects inside the ground contact polygon."""

    kind: Literal["stable"]
    part: Selector | None = None


class Symmetric(_Base):
    """The matched set is its own mirror image across a plane."""

    kind: Literal["symmetric"]
    part: Selector
    plane: Annotated[Axis, BeforeValidator(_plane_normal)] = Field(
        description="normal of the mirror plane ('x' mirrors left/right); 'yz' also means 'x'"
    )
    about: Length | None = Field(None, description="plane coordinate; default the set's centre")


class Size(_Base):
    """The extent along ``axis`` lies in ``[min, max]``."""

    kind: Literal["size"]
    part: Selector
    axis: Axis
    min: Length | None = Field(None, ge=0)
    max: Length | None = Field(None, ge=0)

    @model_validator(mode="after")
    def _needs_a_bound(self) -> Size:
        if self.min is None and self.max is None:
            raise ValueError("size needs 'min' and/or 'max'")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"size: min ({self.min}) is greater than max ({self.max})")
        return self


class EvenlySpaced(_Base):
    """The matched parts' centres along ``axis`` have equal gaps and no two coincide (members may share a
    position only as the rows of a regular grid); with ``around``, their angles about that axis split the
    full turn evenly (blades, spokes, chair arms)."""

    kind: Literal["evenly_spaced"]
    part: Selector
    axis: Axis | None = None
    around: Axis | None = Field(None, description="instead of axis: spacing by angle about this axis")
    center: tuple[Length, Length, Length] | None = Field(
        None, description="a point on the 'around' axis; default the members' mean centre")

    @model_validator(mode="after")
    def _one_axis(self) -> EvenlySpaced:
        if (self.axis is None) == (self.around is None):
            raise ValueError("evenly_spaced takes either 'axis' (along it) or 'around' (about it)")
        return self




class Joint(_Base):
    """A joint with this name exists, with this type ('revolute' has a limit, 'continuous' spins freely),
    axis and limits."""

    kind: Literal["joint"]
    name: str = Field(min_length=1, description="joint name or glob ('wheel_*'): each match is checked")
    type: JointType | None = None
    axis: JointAxis | tuple[float, float, float] | None = Field(
        None, description="world direction at the zero pose: '+x', 'x' (either sense) or a 3-vector"
    )
    limit: tuple[Length, Length] | None = Field(
        None, description="(lower, upper) in joint units (rad for revolute, m for prismatic), each within "
        "limit_tol")
    limit_tol: float | None = Field(None, gt=0, description="default 0.01 rad (revolute) or tol (prismatic)",
                                    json_schema_extra={"x-unit": "joint units"})

    @model_validator(mode="after")
    def _limit_order(self) -> Joint:
        if self.limit is not None and self.limit[0] > self.limit[1]:
            raise ValueError(f"limit lower {self.limit[0]:g} is greater than upper {self.limit[1]:g}")
        return self

    @field_validator("axis")
    @classmethod
    def _nonzero(cls, v):
        if isinstance(v, tuple) and not (
            all(math.isfinite(c) for c in v) and any(abs(c) > 0 for c in v)
        ):
            raise ValueError(f"axis must be a finite non-zero vector, got {v}")
        return v


JointValue = Literal["upper", "lower"] | Length


class JointMotion(_Base):
    """Moving the joint from ``start`` to ``at`` moves each match of ``part`` along ``direction``."""

    kind: Literal["joint_motion"]
    name: str = Field(min_length=1, description="joint name or glob ('door_*')")
    part: Selector
    direction: SignedAxis
    at: JointValue = Field("upper", description="the pose the motion goes to")
    start: JointValue | Literal["rest"] | None = Field(
        None, description="where the motion starts: 'lower', 'upper', 'rest' or a value; default the end of "
        "the limit opposite to at (the lower limit for at='upper'), whatever the rest pose; rest without a limit"
    )


class JointClearance(_Base):
    """Over the joint's range the moving link does not run into the rest."""

    kind: Literal["joint_clearance"]
    name: str = Field(min_length=1, description="joint name or glob ('wheel_*'): each match is checked")
    samples: int = Field(8, ge=2, le=256)
    max_volume: Length | None = Field(None, ge=0, description="extension: allowed new overlap volume")


class Attached(_Base):
    """At rest (and, with ``at``, over the range) the joint's child link touches its parent link."""

    kind: Literal["attached"]
    name: str = Field(min_length=1, description="joint name or glob ('wheel_*'): each match is checked")
    at: Literal["rest", "limits", "range"] = Field(
        "rest", description="extension: also at both ends of the limit, or at samples over the whole range"
    )


class Swing(_Base):
    """Rotation sense: as the joint opens (from ``start`` toward ``at``), the point of ``part`` farthest from
    the joint axis moves toward ``direction`` (a lid's front edge goes up, a door's handle edge comes out)."""

    kind: Literal["swing"]
    name: str = Field(min_length=1, description="joint name or glob")
    part: Selector
    direction: SignedAxis
    at: JointValue = Field("upper", description="the pose the motion goes toward")
    start: JointValue | Literal["rest"] | None = Field(None, description="default as joint_motion")


class Facing(_Base):
    """A face of ``part`` points along ``direction`` within ``angle``: the named face (the part's side that
    looks toward ``face`` at rest, turned with its joints), or else its thinnest axis, signed away from what
    it is attached to (a screen faces the user, a seat faces up)."""

    kind: Literal["facing"]
    part: Selector
    direction: SignedAxis
    face: SignedAxis | None = Field(None, description="the part's face that looks this way at rest")
    angle: float = Field(15.0, gt=0, le=180, description="allowed angle", json_schema_extra={"x-unit": "degrees"})
    at: dict[str, Length] = Field(default_factory=dict, description="joint values first, e.g. {'lid': 1.9}")


class Varies(_Base):
    """The matched parts differ: their sizes along ``axis`` (max - min), or their colours (largest RGB
    distance, 0..1.73), spread by at least ``min`` (books of varied heights and colours)."""

    kind: Literal["varies"]
    part: Selector
    axis: Axis | None = None
    color: bool = Field(False, description="compare colours instead of sizes")
    min: float = Field(gt=0, description="smallest spread", json_schema_extra={"x-unit": "m along axis, or RGB distance 0..1.73 with color"})

    @model_validator(mode="after")
    def _one_measure(self) -> Varies:
        if (self.axis is None) == (not self.color):
            raise ValueError("varies takes either 'axis' (sizes along it) or 'color': true")
        return self


class SimStands(_Base):
    """Physics (MuJoCo, the exported MJCF with a free base): dropped 1 cm onto a floor, its servos holding the
    initial pose, the asset settles upright in place."""

    kind: Literal["sim_stands"]
    max_tilt_deg: float = Field(3.0, gt=0, le=90, description="allowed tilt after settling",
                                json_schema_extra={"x-unit": "degrees"})
    max_shift: Length | None = Field(None, gt=0, description="allowed sliding (scene units); default 5 mm")
    seconds: float = Field(2.0, gt=0, le=10, description="simulated time", json_schema_extra={"x-unit": "s"})


class SimJoint(_Base):
    """Physics (MuJoCo, the exported MJCF): its position servo (force capped at the joint's effort) drives each
    matched joint through its range; it reaches every target without pressing into other parts (a jam names
    the parts in contact; a servo too weak for the load says so)."""

    kind: Literal["sim_joint"]
    name: str = Field("*", min_length=1, description="joint name or glob; '*' is every joint")
    samples: int = Field(6, ge=2, le=32, description="targets from the lower to the upper limit")


class SimContains(_Base):
    """Physics (MuJoCo): a small ball dropped above the container part comes to rest inside it (or on it)."""

    kind: Literal["sim_contains"]
    part: Selector
    at: dict[str, Length] = Field(default_factory=dict, description="joint values first, e.g. {'drawer': 0.25}")
    drop: tuple[Length, Length, Length] | None = Field(None, description="drop point; default above the part's centre")
    radius: Length | None = Field(None, gt=0, description="ball radius; default min(2 cm, 15% of the part's width)")
    mode: Literal["inside", "on"] = Field("inside", description="'inside': below its rim; 'on': on top (a shelf)")


_MODELS = (
    Exists, Count, Contact, SupportedBy, Above, Below, LeftOf, RightOf, InFrontOf, Behind,
    Aligned, Inside, NoOverlap, Connected, Grounded, Stable, Symmetric, Size, EvenlySpaced,
    Joint, JointMotion, JointClearance, Attached, Swing, Facing, Varies, SimStands, SimJoint, SimContains,
)  # fmt: skip
PHYSICS_KINDS = ("sim_stands", "sim_joint", "sim_contains")  # need MuJoCo; off unless asked for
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


class Verdict(BaseModel):
    """The outcome of one constraint or default check."""

    id: str | None = None
    kind: str
    passed: bool
    severity: Severity = "error"
    measured: float | int | list[float] | None = None
    expected: str | None = None
    parts: list[str] = Field(default_factory=list)
    message: str
    hint: str | None = None
    # The repair as code: statements to append to the program after its ``scene = ...`` line
    # (they edit ``scene`` in place with move_part / resize_part / joint fields). None: no safe fix.
    fix: str | None = None


class Report(BaseModel):
    """Every verdict of one check run; ``passed`` ignores failed warnings."""

    passed: bool
    verdicts: list[Verdict]
    summary: str

    @property
    def failures(self) -> list[Verdict]:
        """Failed verdicts, errors first."""
        bad = [v for v in self.verdicts if not v.passed]
        return sorted(bad, key=lambda v: v.severity != "error")

    @classmethod
    def from_verdicts(cls, verdicts: list[Verdict]) -> Report:
        errors = [v for v in verdicts if not v.passed and v.severity == "error"]
        warnings = [v for v in verdicts if not v.passed and v.severity == "warning"]
        ok = len(verdicts) - len(errors) - len(warnings)
        summary = f"{ok}/{len(verdicts)} checks passed"
        if errors:
            summary += f"; {len(errors)} error{'s' if len(errors) != 1 else ''}: " + "; ".join(
                v.message.rstrip(".") for v in errors[:3]
            )
            if len(errors) > 3:
                summary += f"; ... {len(errors) - 3} more"
        if warnings:
            summary += f"; {len(warnings)} warning{'s' if len(warnings) != 1 else ''}"
        return cls(passed=not errors, verdicts=verdicts, summary=summary)
