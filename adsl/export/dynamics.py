"""Joint dynamics shared by the URDF and MJCF exports: losses and servos.

Every moving joint gets what a simulator needs to move like the real thing,
in SI units whatever the scene's unit:

* **damping** (N*s/m or N*m*s/rad, viscous): ``Joint(damping=...)`` or else
  the load the joint carries (its subtree's mass, or inertia about the axis)
  divided by a decay time: :data:`DECAY_S` of 1 s for a limited joint (a
  drawer pushed and let go coasts about its own speed times 1 s) and 20 s
  for a continuous one (a spun wheel or propeller keeps turning).
* **friction** (N or N*m, dry): ``Joint(friction=...)`` or else the weight
  it carries times a bearing coefficient (:data:`BEARING`), times a pin
  radius of :data:`PIN_RADIUS` for a hinge. Small on purpose: a hand-sized
  push (10 N on a drawer) moves every default joint.
* **servo** (MJCF ``<position>`` actuator only): a critically damped position
  servo of :data:`SERVO_HZ` on the carried load. Its gains live in the
  actuator (``kp``, and ``kv`` = the critical damping minus the joint's own),
  so exporting without actuators leaves only the physical damping above.
  The force is clipped to the joint's ``effort``.

URDF writes damping and friction as ``<dynamics>``; MJCF as the joint's
``damping`` and ``frictionloss``. No armature is added: the servo's gains
scale with the load, so light links stay stable without it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adsl.axes import joint_motion

__all__ = [
    "BEARING",
    "DECAY_S",
    "PIN_RADIUS",
    "SERVO_HZ",
    "JointDynamics",
    "joint_dynamics",
    "posed_frames",
    "zero_frames",
]

SERVO_HZ = 10.0  # natural frequency of the exported position servo: holds a lid within ~1 degree of gravity sag
DECAY_S = {"prismatic": 1.0, "revolute": 1.0, "continuous": 20.0}  # s: load / damping
BEARING = {"prismatic": 0.02, "revolute": 0.02, "continuous": 0.005}  # dry friction / carried weight
PIN_RADIUS = 0.005  # m: lever of a hinge's dry friction
GRAVITY = 9.81


@dataclass(frozen=True)
class JointDynamics:
    carried: float  # kg (prismatic) or kg*m^2 about the axis (revolute)
    damping: float  # N*s/m or N*m*s/rad
    friction: float  # N or N*m
    kp: float  # servo stiffness, N/m or N*m/rad
    kv: float  # servo damping on top of ``damping``

    @staticmethod
    def of(
        joint_type: str,
        carried: float,
        weight: float,
        damping: float | None,
        friction: float | None,
        hz: float = SERVO_HZ,
    ) -> JointDynamics:
        carried = max(carried, 1e-9)
        if damping is None:
            damping = carried / DECAY_S[joint_type]
        if friction is None:
            lever = 1.0 if joint_type == "prismatic" else PIN_RADIUS
            friction = BEARING[joint_type] * weight * GRAVITY * lever
        omega = 2 * math.pi * hz
        return JointDynamics(carried, damping, friction, carried * omega**2, max(0.0, 2 * carried * omega - damping))


def joint_dynamics(model, hz: float = SERVO_HZ) -> dict[str, JointDynamics]:
    """URDF joint name -> its :class:`JointDynamics`, the load taken at the zero pose."""
    frames = zero_frames(model)
    links = {link.name: link for link in model.links}
    below: dict[str, list[str]] = {}
    for j in model.joints:
        below.setdefault(j.parent, []).append(j.child)

    def subtree(name: str) -> list[str]:
        return [name, *(n for child in below.get(name, []) for n in subtree(child))]

    out = {}
    for j in model.joints:
        if j.joint_type == "fixed":
            continue
        frame = frames[j.child]
        axis = frame[:3, :3] @ j.axis
        origin = frame[:3, 3]
        carried = mass = 0.0
        for name in subtree(j.child):
            link, f = links[name], frames[name]
            mass += link.mass
            if j.joint_type == "prismatic":
                carried += link.mass
                continue
            rot = f[:3, :3]
            r = rot @ link.center + f[:3, 3] - origin
            r_perp = r - np.dot(r, axis) * axis
            carried += float(axis @ (rot @ link.inertia @ rot.T) @ axis) + link.mass * float(r_perp @ r_perp)
        out[j.name] = JointDynamics.of(j.joint_type, carried, mass, j.damping, j.friction, hz)
    return out


def zero_frames(model) -> dict[str, np.ndarray]:
    """Link -> 4x4 in the root frame at zero joint values."""
    return posed_frames(model, {})


def posed_frames(model, values: dict[str, float]) -> dict[str, np.ndarray]:
    """Link -> 4x4 in the root frame with each joint at ``values[joint name]`` (0 if absent):
    a child sits at ``parent @ origin @ motion(q)``, the URDF/MJCF rule."""
    frames = {model.links[0].name: np.eye(4)}
    pending = list(model.joints)
    while pending:
        rest = []
        for j in pending:
            if j.parent in frames:
                q = values.get(j.name, 0.0)
                frames[j.child] = frames[j.parent] @ j.origin @ joint_motion(j.joint_type, j.axis, q)
            else:
                rest.append(j)
        if len(rest) == len(pending):
            break
        pending = rest
    return frames
