"""Physics checks in MuJoCo: the asset as a simulator sees it.

Each loads the very MJCF that ``export_mjcf`` writes (compiled from the same
text and mesh bytes: bodies, masses, collision geoms and their friction,
joint damping and friction, the position servos with their effort limits,
and the contact excludes between each body and its parent), adds a floor
plane, and answers in the usual verdict format. What a check adds to the
file is said in its verdict:

* ``sim_stands``: the asset exported with ``base="free"``, its joints held at
  their initial values by the exported servos, dropped 1 cm onto a floor,
  settles: it tilts less than ``max_tilt_deg``, slides less than
  ``max_shift`` and neither sinks nor flies off.
* ``sim_joint``: the exported servo of each selected joint is sent from its
  lower to its upper limit in ``samples`` steps, the target moving at most at
  the joint's ``velocity`` (the other joints held at rest); at every step the
  joint must reach its target without its links pressing into the rest (its
  parent excepted, as in the file). A jam names the pose and the parts in
  contact, or says the drive is too weak for the load (raise ``effort``).
* ``sim_contains``: with the joints posed at ``at``, a small ball dropped
  above the container part comes to rest in it (``mode="inside"``: below its
  rim, touching it) or on it (``mode="on"``: a shelf board).

MuJoCo is optional (``pip install 'adsl-mcp[sim]'``) and imported on first use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adsl.checks.context import Context, listing
from adsl.checks.kinematics import find_joints, joint_label, moving_links, pose_words
from adsl.checks.verdicts import Verdict

__all__ = ["PhysicsUnavailable", "check_sim_contains", "check_sim_joint", "check_sim_stands"]

DROP = 0.01  # m: sim_stands starts this far above the floor
SETTLE = 2.0  # s of simulated time for a drop
PRESS_DEPTH = 0.003  # m: contacts deeper than this between a moving link and the rest count as collisions
# m: a moving link measured this deep in its parent (the file excludes that contact, so the simulator never
# pushes them apart) is built into it, as a drawer wider than its bay: the collision pieces fit within 1 mm
PARENT_DEPTH = 0.001
STEP_RAMP, STEP_HOLD = 0.15, 0.15  # s per sim_joint target: ramp there (at least), then hold (at least)
HOLD_MAX = 2.0  # s: a target not reached this long after its ramp is missed
EFFORT_MARGIN = 1.5  # the effort a too-weak hint asks for: the holding load and half again, to move it too
STAND_NOTE = " (held on a stand 1 cm above the floor: the file lets it roll free on its wheels)."


class PhysicsUnavailable(RuntimeError):
    """MuJoCo is not installed."""


def _mujoco():
    try:
        import mujoco
    except ImportError:
        raise PhysicsUnavailable(
            "physics checks need MuJoCo, which is not installed: pip install 'adsl-mcp[sim]'"
        ) from None
    return mujoco


@dataclass
class _Sim:
    model: object
    data: object
    scale: float  # metres per scene unit
    geom_part: dict[int, str]  # geom id -> part path (collision geoms only)
    body_links: dict[int, str]  # body id -> DSL link merged into it (the body's own)
    link_body: dict[str, int]  # DSL link -> body id
    urdf: object  # the exporter's UrdfModel
    on_stand: bool = False  # a root that rolls on wheels in the file, held fixed DROP above the floor


def _build(scene, *, base: str = "auto", edit=None, stand: bool = False) -> _Sim:
    """The MJCF ``export_mjcf(scene, ..., base=base)`` writes, compiled, plus a floor plane.

    With ``stand``, an asset whose root the file sets free on its wheels is held fixed
    ``DROP`` above the floor instead, as on a test stand: driving one wheel of a cart on a
    floor would roll and turn the cart against its other wheels, not test the joint."""
    mujoco = _mujoco()
    from adsl.export._prepare import UNIT_SCALE
    from adsl.export.mjcf import mjcf_files, root_is_free
    from adsl.export.urdf import build_model

    scale = UNIT_SCALE.get(scene.units, 1.0)
    model = build_model(scene, scale=scale)
    on_stand = stand and root_is_free(model, base)
    files = mjcf_files(model, "sim", base="fixed" if on_stand else base)
    xml = files.pop("sim.xml").decode("utf-8")
    spec = mujoco.MjSpec.from_string(xml, assets={k: v for k, v in files.items() if not k.endswith(".json")})
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    if on_stand:
        root = spec.worldbody.first_body()
        root.pos = [root.pos[0], root.pos[1], root.pos[2] + DROP]
    if edit is not None:
        edit(spec, mujoco)
    compiled = spec.compile()
    data = mujoco.MjData(compiled)
    geom_part = {}
    for link in model.links:
        for i, geom in enumerate(link.geoms):
            geom_part[compiled.geom(f"{link.name}_collision_{i}").id] = geom.part
    link_body = {dsl: compiled.body(urdf).id for dsl, urdf in model.link_names.items()}
    body_links = {compiled.body(urdf).id: dsl for urdf, dsl in model.link_frames.items()}
    if compiled.nkey:
        mujoco.mj_resetDataKeyframe(compiled, data, 0)
    return _Sim(compiled, data, scale, geom_part, body_links, link_body, model, on_stand)


def _step(sim: _Sim, seconds: float) -> None:
    mujoco = _mujoco()
    for _ in range(max(1, int(round(seconds / sim.model.opt.timestep)))):
        mujoco.mj_step(sim.model, sim.data)


def _contacts(sim: _Sim, moving_bodies: set[int] | None = None, min_depth: float = 0.0):
    """``[(depth m, part a, part b)]`` of current contacts deeper than ``min_depth``,
    deepest first; with ``moving_bodies``, only those between that set and the rest."""
    out = []
    m, d = sim.model, sim.data
    for k in range(d.ncon):
        c = d.contact[k]
        g1, g2 = int(c.geom1), int(c.geom2)
        if moving_bodies is not None:
            inside = (m.geom_bodyid[g1] in moving_bodies, m.geom_bodyid[g2] in moving_bodies)
            if inside[0] == inside[1]:
                continue
            if inside[1]:
                g1, g2 = g2, g1
        if -c.dist > min_depth:
            out.append((-float(c.dist), sim.geom_part.get(g1, "floor"), sim.geom_part.get(g2, "floor")))
    return sorted(out, reverse=True)


def _excluded_overlaps(sim: _Sim, pairs: list[tuple[int, int]], min_depth: float):
    """``[(depth m, part a, part b)]`` of geom pairs the file excludes from contact
    (a body and its parent) that interpenetrate deeper than ``min_depth``: measured,
    not simulated, so a door swinging through its carcass is still seen."""
    mujoco = _mujoco()
    out = []
    for g1, g2 in pairs:
        depth = -mujoco.mj_geomDistance(sim.model, sim.data, g1, g2, 0.0, None)
        if depth > min_depth:
            out.append((depth, sim.geom_part.get(g1, "?"), sim.geom_part.get(g2, "?")))
    return sorted(out, reverse=True)


def _parent_pairs(sim: _Sim, child_body: int) -> list[tuple[int, int]]:
    """Collision geom pairs between ``child_body`` and its parent body."""
    m = sim.model
    parent = int(m.body_parentid[child_body])
    geoms = [g for g in sim.geom_part if m.geom_bodyid[g] == child_body]
    others = [g for g in sim.geom_part if m.geom_bodyid[g] == parent]
    return [(a, b) for a in geoms for b in others]


def _contact_words(contacts, scale: float, ctx: Context) -> str:
    pairs = list(dict.fromkeys(f"{a} against {b}" for _, a, b in contacts))
    return f"{listing(pairs, 4)} (deepest {ctx.f(contacts[0][0] / scale)})"


# -- sim_stands --------------------------------------------------------------
def check_sim_stands(ctx: Context) -> Verdict:
    c, scene = ctx.constraint, ctx.geo.scene
    lift = {}

    def raise_up(spec, mujoco):
        body = spec.worldbody.first_body()
        lift["body"] = body.name
        body.pos = [body.pos[0], body.pos[1], body.pos[2] + lift["dz"]]

    scale = _scale(scene)
    lift["dz"] = DROP - float(scene.bounds[0][2]) * scale
    sim = _build(scene, base="free", edit=raise_up)
    base = sim.model.body(lift["body"]).id
    _mujoco().mj_forward(sim.model, sim.data)
    start_pos, start_rot = sim.data.xpos[base].copy(), sim.data.xmat[base].reshape(3, 3).copy()

    def tilt_of(rot: np.ndarray) -> float:
        return math.degrees(math.acos(np.clip(((start_rot.T @ rot).trace() - 1) / 2, -1.0, 1.0)))

    fell = None  # the up axis when it first tilted past the limit: the way it fell (it may roll on after)
    for _ in range(20):
        _step(sim, c.seconds / 20)
        rot = sim.data.xmat[base].reshape(3, 3)
        if fell is None and tilt_of(rot) > c.max_tilt_deg:
            fell = rot[:, 2].copy()
    pos, rot = sim.data.xpos[base], sim.data.xmat[base].reshape(3, 3)
    tilt = tilt_of(rot)
    shift = float(np.linalg.norm((pos - start_pos)[:2])) / sim.scale
    sink = (start_pos[2] - DROP - pos[2]) / sim.scale  # below resting on the floor
    speed = float(np.linalg.norm(sim.data.qvel[:3])) / sim.scale
    max_shift = c.max_shift if c.max_shift is not None else 0.005 / sim.scale
    parts = [p.path for p in scene.parts]
    expected = f"tilt < {c.max_tilt_deg:g} deg, slide < {ctx.f(max_shift)}, at rest after {c.seconds:g} s"
    measured = [round(tilt, 3), shift]
    # Risen by more than its own size: thrown up. (One that tips over can lift its frame's origin
    # a few cm, as the lamp's base does lying on its rim: that is tipping, judged below.)
    size = float(np.linalg.norm(scene.bounds[1] - scene.bounds[0])) * scale
    if not np.isfinite(pos).all() or pos[2] - start_pos[2] > max(0.05, size) or speed > 1.0 / sim.scale:
        return ctx.verdict(False, f"in MuJoCo the asset flies off or never settles (moving at {speed:.3g} units/s "
                           f"after {c.seconds:g} s).", measured=measured, expected=expected, parts=parts,
                           hint="Parts that interpenetrate push each other apart in a simulator: separate them "
                                "(the no_overlap default check names them).")  # fmt: skip
    if sink > 0.02 / sim.scale:
        return ctx.verdict(
            False,
            f"in MuJoCo the asset sinks {ctx.f(sink)} into the floor.",
            measured=measured,
            expected=expected,
            parts=parts,
            hint="Its collision geometry misses its lowest parts; export with collision='auto'.",
        )
    if tilt > c.max_tilt_deg or shift > max_shift:
        axis = (fell if fell is not None else rot[:, 2]) - start_rot[:, 2]
        toward = _compass(axis)
        low = _contacts(sim)
        feet = listing(
            sorted({a for _, a, b in low if b == "floor"} | {b for _, a, b in low if a == "floor"}) or ["none"], 4
        )
        return ctx.verdict(False, f"in MuJoCo the asset tips over: dropped 1 cm onto a floor it tilts "
                           f"{tilt:.1f} deg towards {toward} and slides {ctx.f(shift)} (standing on: {feet}).",
                           measured=measured, expected=expected, parts=parts,
                           hint="Its centre of mass is outside what it stands on: widen or weigh down the base "
                                "(material='steel' or set_density on it), or lighten the top.")  # fmt: skip
    return ctx.verdict(
        True,
        f"in MuJoCo (the MJCF exported with base='free', its servos holding the initial "
        f"pose), dropped 1 cm onto a floor, the asset settles: tilt {tilt:.2f} deg, "
        f"slide {ctx.f(shift)}.",
        measured=measured,
        expected=expected,
        parts=parts,
    )


def _compass(v: np.ndarray) -> str:
    if np.linalg.norm(v[:2]) < 1e-9:
        return "nowhere"
    names = [("+x (right)", (1, 0)), ("-x (left)", (-1, 0)), ("+y (back)", (0, 1)), ("-y (front)", (0, -1))]
    return max(names, key=lambda n: float(np.dot(v[:2], n[1])))[0]


def _scale(scene) -> float:
    from adsl.export._prepare import UNIT_SCALE

    return UNIT_SCALE.get(scene.units, 1.0)


# -- sim_joint ---------------------------------------------------------------
def check_sim_joint(ctx: Context) -> Verdict:
    scene = ctx.geo.scene
    joints = [j for j in find_joints(scene, ctx.constraint.name) if j.joint_type != "fixed"]
    if not joints:
        return ctx.verdict(
            False,
            f"no moving joint matches {ctx.constraint.name!r}.",
            parts=[],
            hint="Name a revolute or prismatic joint (or '*' for all).",
        )
    sim = _build(scene, stand=True)
    verdicts = [_drive(ctx, sim, j) for j in joints]
    if sim.on_stand:  # said once, on the verdict the agent reads
        verdicts = [v.model_copy(update={"message": v.message.rstrip(".") + STAND_NOTE}) for v in verdicts]
    bad = [v for v in verdicts if not v.passed]
    if len(verdicts) == 1:
        return verdicts[0]
    if not bad:
        return ctx.verdict(
            True,
            f"in MuJoCo, driven by the exported servos, all {len(joints)} joints reach every "
            f"target through their range ({listing([j.name for j in joints])})"
            f"{STAND_NOTE if sim.on_stand else '.'}",
            parts=[p for v in verdicts for p in v.parts],
        )
    first = bad[0]
    more = f" ({len(bad) - 1} more joint(s) fail too)" if len(bad) > 1 else ""
    fixes = [v.fix for v in bad]  # one edit for every failing joint, when each has one (as over_joints does)
    return ctx.verdict(
        False,
        first.message.rstrip(".") + more + ".",
        measured=first.measured,
        expected=first.expected,
        parts=[p for v in bad for p in v.parts],
        hint=first.hint,
        fix="; ".join(fixes) if all(fixes) else None,
    )


def _drive(ctx: Context, sim: _Sim, j) -> Verdict:
    mujoco = _mujoco()
    m, d = sim.model, sim.data
    label = joint_label(ctx, j)
    mujoco.mj_resetDataKeyframe(m, d, 0) if m.nkey else mujoco.mj_resetData(m, d)
    jid = m.joint(_urdf_joint(sim, j)).id
    act = m.actuator(m.joint(jid).name).id
    adr = m.jnt_qposadr[jid]
    lo, hi = j.limit if j.limit is not None else (0.0, 2 * math.pi)
    if not (math.isfinite(lo) and math.isfinite(hi)):  # NaN compares false: every target would "pass"
        return ctx.verdict(
            False,
            f"joint {label!r} has a limit of ({lo}, {hi}), which cannot be driven.",
            expected="finite limits",
            hint="Give the joint finite limits (lower < upper).",
        )
    unit = 1.0 if j.joint_type != "prismatic" else sim.scale
    lo_m, hi_m = lo * unit, hi * unit
    tol = max(0.035 if j.joint_type != "prismatic" else 0.002, 0.03 * (hi_m - lo_m))
    moving = {sim.link_body[name] for name in moving_links(ctx.geo.scene, j)}
    d.qpos[adr], d.ctrl[act] = lo_m, lo_m
    mujoco.mj_forward(m, d)
    excluded = _parent_pairs(sim, int(m.jnt_bodyid[jid]))
    start = _contacts(sim, moving, PRESS_DEPTH) + _excluded_overlaps(sim, excluded, PARENT_DEPTH)
    parts = sorted({p.path for p in ctx.geo.scene.parts if p.link in moving_links(ctx.geo.scene, j)})
    expected = f"reaches every target from {pose_words(j, lo)} to {pose_words(j, hi)} within {tol:.3g}"
    if start:
        depth, a, b = start[0]
        return _unless_contradicted(
            ctx,
            j,
            ctx.verdict(
                False,
                f"in MuJoCo joint {label!r} at {pose_words(j, lo)} already presses "
                f"{_contact_words(start, sim.scale, ctx)}.",
                parts=parts + sorted({b for _, _, b in start}),
                expected=expected,
                hint=f"{a} is built {ctx.f(depth / sim.scale)} into {b} at the lower limit: make it smaller or move it "
                "clear there (no_overlap gives the exact edit), or change the limit.",
            ),
        )
    _step(sim, 0.2)
    urdf = next(u for u in sim.urdf.joints if u.name == m.joint(jid).name)
    samples = ctx.constraint.samples
    previous = lo_m
    dof = m.jnt_dofadr[jid]
    for k in range(1, samples + 1):
        target = lo_m + (hi_m - lo_m) * k / samples
        # The target moves no faster than the joint's velocity limit, as a controller would send it.
        steps = max(1, int(max(STEP_RAMP, abs(target - previous) / max(urdf.velocity, 1e-6)) / m.opt.timestep))
        for s in range(steps):
            d.ctrl[act] = previous + (target - previous) * (s + 1) / steps
            mujoco.mj_step(m, d)
        _step(sim, STEP_HOLD)
        for _ in range(int(HOLD_MAX / m.opt.timestep)):
            if abs(float(d.qpos[adr]) - target) <= 0.5 * tol and abs(float(d.qvel[dof])) < 0.05:
                break
            mujoco.mj_step(m, d)
        previous = target
        q = float(d.qpos[adr])
        pressing = sorted(
            _contacts(sim, moving, PRESS_DEPTH) + _excluded_overlaps(sim, excluded, PARENT_DEPTH), reverse=True
        )
        if abs(q - target) > tol or pressing:
            q_dsl, t_dsl = q / unit, target / unit
            what = (
                f"stops at {q_dsl:.4g} short of the target {t_dsl:.4g}"
                if abs(q - target) > tol
                else f"reaches {t_dsl:.4g} only by pushing into the rest"
            )
            contacts = pressing or _contacts(sim, moving, 0.0)
            if contacts:
                return _unless_contradicted(ctx, j, ctx.verdict(
                                   False, f"in MuJoCo joint {label!r} jams: driven from {pose_words(j, lo)} "
                                   f"towards {pose_words(j, hi)}, it {what}: "
                                   f"{_contact_words(contacts, sim.scale, ctx)}.", measured=q_dsl,
                                   expected=expected, parts=parts + sorted({b for _, _, b in contacts}),
                                   hint="The moving part runs into the named part: check the hinge edge and axis "
                                        "sign (a door hinges on its outer edge and swings away from the carcass), "
                                        "the limit, or the clearance around it."))  # fmt: skip
            force = "N" if j.joint_type == "prismatic" else "N*m"
            load = _holding_load(sim, jid, np.linspace(lo_m, hi_m, samples + 1))
            return ctx.verdict(
                False,
                f"in MuJoCo joint {label!r} is too weak for its load: the exported servo "
                f"(effort {urdf.effort:g} {force}), driven from {pose_words(j, lo)} towards "
                f"{pose_words(j, hi)}, {what} without touching anything; holding it needs up to "
                f"{load:.3g} {force} (gravity and joint friction).",
                measured=q_dsl,
                expected=expected,
                parts=parts,
                hint=f"Give the joint effort={_round_up(EFFORT_MARGIN * load)} (now "
                f"{urdf.effort:g} {force}), or lighten the moving part.",
            )
    return ctx.verdict(
        True,
        f"in MuJoCo, driven by the exported servo (effort {urdf.effort:g}), joint {label!r} "
        f"reaches all {samples} targets from {pose_words(j, lo)} to {pose_words(j, hi)}.",
        measured=float(d.qpos[adr]) / unit,
        expected=expected,
        parts=parts,
    )


def _holding_load(sim: _Sim, jid: int, targets) -> float:
    """The largest force or torque (SI) the joint's servo must give to hold each target still:
    gravity on everything the joint carries plus the joint's dry friction (no motion, no contacts)."""
    mujoco = _mujoco()
    m = sim.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0) if m.nkey else mujoco.mj_resetData(m, d)
    adr, dof = m.jnt_qposadr[jid], m.jnt_dofadr[jid]
    load = 0.0
    for q in targets:
        d.qpos[adr] = q
        mujoco.mj_forward(m, d)
        load = max(load, abs(float(d.qfrc_bias[dof])))
    return load + float(m.dof_frictionloss[dof])


def _round_up(x: float) -> float:
    """``x`` rounded up to two significant digits: an effort to write in a program."""
    if x <= 0:
        return 0.1
    step = 10.0 ** (math.floor(math.log10(x)) - 1)
    return float(f"{math.ceil(x / step - 1e-9) * step:.2g}")


def _unless_contradicted(ctx: Context, j, verdict: Verdict) -> Verdict:
    """A jam that the exact sweep on the real solids does not see is most
    likely the export's simplified collision shapes (primitives and convex
    pieces fill a notch or opening a hinge barrel sits in): say so, and name
    the collision mode, rather than send the agent to move a correct part."""
    if verdict.passed:
        return verdict
    from adsl.checks.joint_kinds import JointClearance
    from adsl.checks.joints import clearance_verdict

    sweep = JointClearance(kind="joint_clearance", name=j.name, samples=max(8, ctx.constraint.samples))
    exact = clearance_verdict(Context.of(ctx.geo, sweep), j)
    if not exact.passed and exact.fix:  # the sweep on the solids knows the exact repair (flip the axis ...)
        return verdict.model_copy(update={"hint": exact.hint, "fix": exact.fix})
    if not exact.passed or _overlaps_at_rest(ctx, j, verdict.parts):
        return verdict
    note = (
        f" The exact check on the solids disagrees: joint_clearance finds no collision over the same range "
        f"({exact.message.rstrip('.')}), so the likely cause is the collision mode 'auto' of the physics "
        "model (exact primitives, else convex pieces, which can fill the opening a part moves in)."
    )
    return verdict.model_copy(
        update={
            "message": verdict.message.rstrip(".") + "." + note,
            "hint": "Trust the exact checks for the geometry. sim_joint always simulates collision 'auto'; for a "
            "simulator, export with collision='mesh', or split the concave part so each piece's convex hull "
            "leaves the opening free.",
        }
    )


def _overlaps_at_rest(ctx: Context, j, parts: list[str]) -> bool:
    """Whether a moving part of ``j`` already interpenetrates one of ``parts`` on the real solids
    (deeper than PARENT_DEPTH): joint_clearance counts only new overlap, so it passes a drawer
    built wider than its bay, which is a real jam and not the collision shapes."""
    geo = ctx.geo
    moving = moving_links(geo.scene, j)
    named = set(parts)
    mov = [i for i, p in enumerate(geo.scene.parts) if p.link in moving]
    rest = [i for i, p in enumerate(geo.scene.parts) if p.link not in moving and p.path in named]
    return any(geo.overlap(a, b)[1] > PARENT_DEPTH / _scale(geo.scene) for a, b in geo.near_pairs(mov, rest))


def _urdf_joint(sim: _Sim, j) -> str:
    """The MJCF joint name of DSL joint ``j`` (sanitised and made unique like URDF names)."""
    m = sim.model
    child = sim.link_body[j.child]
    for k in range(m.njnt):
        if m.jnt_bodyid[k] == child and m.jnt_type[k] in (2, 3):  # slide, hinge
            return m.joint(k).name
    raise ValueError(f"joint {j.name!r} has no MuJoCo joint")


# -- sim_contains ------------------------------------------------------------
def check_sim_contains(ctx: Context) -> Verdict:
    c, geo = ctx.constraint, ctx.geo
    scene = geo.scene
    for name in c.at:
        find_joints(scene, name)  # a clear error for a bad joint name
    values = {find_joints(scene, n)[0].name: float(q) for n, q in c.at.items()}
    posed = scene.posed(values) if values else scene
    leaves = ctx.leaves(c.part)
    box = np.stack(
        [
            np.min([posed.parts[i].bounds[0] for i in leaves], axis=0),
            np.max([posed.parts[i].bounds[1] for i in leaves], axis=0),
        ]
    )
    size = box[1] - box[0]
    radius = c.radius if c.radius is not None else min(0.02 / _scale(scene), 0.15 * float(min(size[:2])))
    drop = (
        np.asarray(c.drop, dtype=float)
        if c.drop is not None
        else np.array([*(box[0][:2] + box[1][:2]) / 2, box[1][2] + 2 * radius])
    )
    scale = _scale(scene)

    def add_probe(spec, mujoco):
        body = spec.worldbody.add_body(name="probe", pos=(drop * scale).tolist())
        body.add_freejoint()
        body.add_geom(name="probe", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius * scale, 0, 0], density=1000)

    sim = _build(scene, edit=add_probe)
    m, d = sim.model, sim.data
    for jname, q in scene.joint_values(values).items():
        j = scene.joint(jname)
        if j.joint_type == "fixed":
            continue
        unit = scale if j.joint_type == "prismatic" else 1.0
        jid = m.joint(_urdf_joint(sim, j)).id
        d.qpos[m.jnt_qposadr[jid]] = q * unit
        d.ctrl[m.actuator(m.joint(jid).name).id] = q * unit
    _mujoco().mj_forward(m, d)
    probe = m.body("probe").id
    _step(sim, SETTLE)
    at = d.xpos[probe] / scale
    container = {scene.parts[i].path for i in leaves}
    touching = [b for _, a, b in _contacts(sim, {probe}, -1e-4)]
    in_xy = bool(((at[:2] >= box[0][:2]) & (at[:2] <= box[1][:2])).all())
    top_ok = at[2] < box[1][2] if c.mode == "inside" else at[2] < box[1][2] + 1.5 * radius
    rests = bool(np.linalg.norm(d.qvel[m.jnt_dofadr[m.body_jntadr[probe]] :][:3]) < 0.05)
    ok = in_xy and top_ok and at[2] > box[0][2] and any(t in container for t in touching) and rests
    where = f"({', '.join(ctx.f(x) for x in at)})"
    on = listing(sorted(set(touching)), 3) if touching else "nothing"
    expected = f"a ball of radius {ctx.f(radius)} dropped at ({', '.join(ctx.f(x) for x in drop)}) rests " + (
        f"inside {c.part}" if c.mode == "inside" else f"on {c.part}"
    )
    if ok:
        return ctx.verdict(
            True,
            f"in MuJoCo the ball comes to rest {'in' if c.mode == 'inside' else 'on'} "
            f"{c.part} at {where}, touching {on}.",
            measured=at.tolist(),
            expected=expected,
            parts=sorted(container),
        )
    drift = float(np.linalg.norm(at[:2] - drop[:2]))
    on_it = any(t in container for t in touching)
    why = (
        "it is still moving"
        if in_xy and top_ok and on_it and not rests
        else f"it is not below the top of {c.part} (z {ctx.f(box[1][2])}): 'inside' means below the rim of the "
        "part named"
        if in_xy and on_it and not top_ok
        else f"it does not touch {c.part}"
        if not on_it
        else ""
    )
    message = (
        f"in MuJoCo the ball dropped into {c.part} ends at {where}, {ctx.f(drift)} from where it fell, "
        f"resting on {on}" + (f"; {why}." if why else ".")
    )
    if why.startswith("it is not below"):  # it lies on top of the named part: its floor alone, or a closed lid
        return ctx.verdict(
            False,
            message,
            measured=at.tolist(),
            expected=expected,
            parts=sorted(container),
            hint="If a lid or cover closes it, pass at= to open it; if the part is only its floor, "
            "name the whole container (the group of floor and walls, or '.'); mode='on' "
            "checks a ball lying on top (a shelf).",
        )
    return ctx.verdict(False, message, measured=at.tolist(), expected=expected,
                       parts=sorted(container),
                       hint="Either the container's collision pieces bridge its opening (a free-form part gets "
                            "at most 16 convex pieces; a vessel built with revolve(..., wall=) or Tube gets ring "
                            "pieces that follow its wall), the opening is covered at this pose (pass at= to open "
                            "it), or the drop point misses it (pass drop=).")  # fmt: skip
