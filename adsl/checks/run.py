"""Validate constraints, dispatch each to its kind's checker, build the report."""

from __future__ import annotations

import json
from collections.abc import Iterable
from typing import Any

from adsl.checks import joints, motion, orientation, relations, structure, symmetry
from adsl.checks.constraint_fields import _Base
from adsl.checks.context import Context
from adsl.checks.defaults import default_verdicts
from adsl.checks.geometry import Geometry, geometry_of
from adsl.checks.schema import _model_of, parse_constraint
from adsl.checks.verdicts import Report, Verdict
from adsl.errors import ConstraintError, JointError, SelectorError
from adsl.scene import Scene

__all__ = ["as_scene", "check_constraints", "default_checks", "not_run", "run_constraint", "with_not_run"]

CHECKERS = {
    "exists": structure.check_exists,
    "count": structure.check_count,
    "contact": relations.check_contact,
    "supported_by": relations.check_supported_by,
    "aligned": relations.check_aligned,
    "inside": relations.check_inside,
    "no_overlap": relations.check_no_overlap,
    "connected": structure.check_connected,
    "grounded": structure.check_grounded,
    "stable": structure.check_stable,
    "symmetric": symmetry.check_symmetric,
    "size": structure.check_size,
    "evenly_spaced": structure.check_evenly_spaced,
    "joint": joints.check_joint,
    "joint_motion": motion.check_joint_motion,
    "joint_clearance": joints.check_joint_clearance,
    "attached": joints.check_attached,
    "swing": motion.check_swing,
    "facing": orientation.check_facing,
    "varies": structure.check_varies,
    **{kind: relations.check_direction for kind in relations.DIRECTIONS},
    **{kind: (lambda ctx, k=kind: _physics(k, ctx)) for kind in ("sim_stands", "sim_joint", "sim_contains")},
}


def _physics(kind: str, ctx: Context) -> Verdict:
    """The MuJoCo checks, imported on first use (MuJoCo is an optional extra)."""
    from adsl.checks import physics

    try:
        return getattr(physics, f"check_{kind}")(ctx)
    except physics.PhysicsUnavailable as exc:
        return ctx.verdict(False, f"{exc}.", parts=[], hint="Install the [sim] extra, or drop the sim_* checks.")


def not_run(constraints: Iterable[Any], why: str) -> list[Verdict]:
    """Verdicts for checks that did not finish (a time-out, a stopped
    worker): failed errors that say "not run", never passes."""
    out = []
    for c in constraints:
        kind = c.get("kind", "invalid") if isinstance(c, dict) else getattr(c, "kind", "invalid")
        cid = c.get("id") if isinstance(c, dict) else getattr(c, "id", None)
        out.append(Verdict(id=cid or f"{kind}:not_run", kind=str(kind), passed=False, severity="error",
                           message=f"not run: {why.rstrip('.')}.",
                           hint="Nothing was decided: run this check again on a simpler scene (fewer or coarser "
                                "parts) or on its own."))  # fmt: skip
    return out


def with_not_run(report: dict | None, constraints: Iterable[Any], why: str) -> dict:
    """``report`` (a dumped Report) plus a not-run verdict for each of ``constraints``."""
    verdicts = [Verdict(**v) for v in (report or {}).get("verdicts", [])] + not_run(constraints, why)
    return Report.from_verdicts(verdicts).model_dump(mode="json")


def as_scene(asset_or_scene: Any) -> Scene:
    """A Scene passes through; an Asset is evaluated (cached) by ``adsl.evaluate``."""
    if isinstance(asset_or_scene, Scene):
        return asset_or_scene
    from adsl.evaluate import as_scene as evaluate_as_scene  # only Assets need the geometry kernel

    return evaluate_as_scene(asset_or_scene)


def run_constraint(geo: Geometry, constraint) -> Verdict:
    """One verdict for one validated constraint; selector and joint-name
    errors become failed verdicts listing the closest names."""
    ctx = Context.of(geo, constraint)
    try:
        return CHECKERS[constraint.kind](ctx)
    except SelectorError as exc:
        hint = ("Use an existing path (segments joined by '/', globs like leg_* and ** "
                "allowed, '.' for the whole asset); the part tree lists every path.")  # fmt: skip
        head, _, rest = exc.selector.partition("/")
        if rest and _matches(geo, rest):  # 'Chair/seat' or 'scene/seat': the root has no segment
            hint = f"Paths start below the root asset: drop the leading '{head}/' and write {rest!r}."
        return ctx.verdict(False, str(exc) + ".", parts=[], expected="at least one matching part", hint=hint)
    except JointError as exc:
        return ctx.verdict(False, str(exc) + ".", expected="an existing joint",
                           hint="Name the joint as created (joint_name= or the child part's name).")  # fmt: skip
    except MemoryError:
        raise
    except (ArithmeticError, ValueError) as exc:  # numbers the checker cannot handle (1e300, overflow): no pass
        return ctx.verdict(
            False,
            f"the {constraint.kind} check could not be computed on this scene ({type(exc).__name__}: {exc}).",
            hint="Look for parts of extreme size or position "
            "(e.g. a scale of 1e300) and bring them to the asset's scale; then re-run.",
        )


def _matches(geo: Geometry, selector: str) -> bool:
    try:
        return bool(geo.index.select(selector))
    except SelectorError:
        return False


def _invalid(item: Any, message: str) -> Verdict:
    return Verdict(
        id=item.get("id") if isinstance(item, dict) and isinstance(item.get("id"), str) else None,
        kind="invalid",
        passed=False,
        message=message,
        hint=_fields_hint(item),
    )


def _fields_hint(item: Any) -> str:
    """How to write the constraint right: the fields its kind takes, required first."""
    model = _model_of(item.get("kind")) if isinstance(item, dict) else None
    if model is None:
        return ("Set `kind` to one of the kinds listed; each kind's fields are in the "
                "check_constraints tool description (or constraint_schema()).")  # fmt: skip
    fields = {n: f for n, f in model.model_fields.items() if n != "kind"}
    required = [n for n, f in fields.items() if f.is_required()]
    # the kind's own options first, then the ones every kind shares
    optional = sorted((n for n, f in fields.items() if not f.is_required()), key=lambda n: n in _Base.model_fields)
    purpose = " ".join((model.__doc__ or "").replace("``", "`").split())
    needs = f"needs {', '.join(required)}; optional:" if required else "has only optional fields:"
    return (f"Fix the named field. {item['kind']} {needs} "
            f"{', '.join(optional)}." + (f" ({purpose})" if purpose else ""))  # fmt: skip


def _items(constraints: Any) -> list[Any]:
    if constraints is None:
        return []
    if isinstance(constraints, (str, bytes)):
        try:
            constraints = json.loads(constraints)
        except json.JSONDecodeError as exc:
            raise ConstraintError(f"constraints: not valid JSON ({exc})") from None
    if isinstance(constraints, dict) or hasattr(constraints, "kind"):
        return [constraints]
    if not isinstance(constraints, Iterable):
        raise ConstraintError(f"constraints must be a list of constraint objects, got {type(constraints).__name__}")
    return list(constraints)


def check_constraints(asset_or_scene: Any, constraints: Any = (), defaults: bool = True) -> Report:
    """Check constraints (dicts, JSON text or models) on an asset or scene.

    Parameters
    ----------
    asset_or_scene : Asset or Scene
        An Asset is evaluated first (cached).
    constraints : list of dict or constraint models
        Each is validated; a malformed one yields a failed verdict of kind
        ``"invalid"`` whose message names the field, and the others still run.
    defaults : bool
        Also run the default checks (empty, degenerate, floating, overlaps,
        floor, joints).

    Returns
    -------
    Report
        ``passed`` is true when no verdict of severity ``error`` failed.
    """
    geo = geometry_of(as_scene(asset_or_scene))
    verdicts = default_verdicts(geo) if defaults else []
    for item in _items(constraints):
        try:
            constraint = parse_constraint(item)
        except ValueError as exc:
            verdicts.append(_invalid(item, str(exc)))
            continue
        verdicts.append(run_constraint(geo, constraint))
    return Report.from_verdicts(verdicts)


def default_checks(asset_or_scene: Any) -> Report:
    """Only the default checks (what runs after every execution without a plan)."""
    return Report.from_verdicts(default_verdicts(geometry_of(as_scene(asset_or_scene))))
