"""Small rigid-transform helpers shared by the GLB and URDF writers."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["apply", "quaternion_xyzw", "rpy", "fmt"]


def apply(matrix: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """``matrix`` (4, 4) applied to ``vertices`` (n, 3)."""
    return vertices @ matrix[:3, :3].T + matrix[:3, 3]


def quaternion_xyzw(rot: np.ndarray) -> list[float]:
    """Unit quaternion ``[x, y, z, w]`` (glTF order) of a 3x3 rotation, ``w >= 0``."""
    m = rot
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.asarray(q, dtype=np.float64)
    q /= np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    return [float(c) for c in q]


def rpy(rot: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a 3x3 rotation: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    sy = -rot[2, 0]
    if abs(sy) < 1.0 - 1e-12:
        pitch = math.asin(max(-1.0, min(1.0, sy)))
        roll = math.atan2(rot[2, 1], rot[2, 2])
        yaw = math.atan2(rot[1, 0], rot[0, 0])
    else:
        # Gimbal lock (pitch = +-90 deg): only roll -+ yaw is defined; put it all in roll.
        pitch = math.copysign(math.pi / 2, sy)
        yaw = 0.0
        roll = math.atan2(-rot[1, 2], rot[1, 1])
    return roll, pitch, yaw


def fmt(*values: float) -> str:
    """Numbers for XML attributes: 15 significant digits, no ``-0``."""
    out = []
    for v in values:
        text = f"{float(v):.15g}"
        out.append("0" if text in ("-0", "0") or abs(float(v)) < 1e-15 else text)
    return " ".join(out)
