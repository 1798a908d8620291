"""Articulated test scenes for the exporter tests, built by hand as Scenes.

Parts are given at the construction (zero) pose, as the DSL builds them; the
scene is then posed at the joints' initial values, which is what evaluation
returns.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from adsl.scene import JointSpec, Link, Part, Scene


def box(path, link, center, extents, color=(0.8, 0.8, 0.8), alpha=1.0):
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(center)
    return Part(path=path, link=link, vertices=mesh.vertices, faces=mesh.faces, color=color, alpha=alpha, kind="cube")


def cylinder(path, link, center, radius, height, color=(0.8, 0.8, 0.8)):
    mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=24)
    mesh.apply_translation(center)
    return Part(path=path, link=link, vertices=mesh.vertices, faces=mesh.faces, color=color, kind="cylinder")


def translation(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def joint(name, kind, parent, child, origin, axis, limit=None, initial=0.0, path=None):
    origin = np.asarray(origin, dtype=float)
    # The DSL stores the axis in the parent frame: R_origin @ axis_in_joint_frame.
    axis_parent = origin[:3, :3] @ np.asarray(axis, dtype=float)
    return JointSpec(
        name=name,
        joint_type=kind,
        parent=parent,
        child=child,
        origin=origin,
        axis=axis_parent,
        limit=limit,
        initial=initial,
        path=path or child,
    )


def _posed(scene: Scene, initial: dict[str, float]) -> Scene:
    return scene.posed(initial)


def laptop() -> Scene:
    """The reference's laptop: a lid hinged about -x, open at 1.83 rad."""
    scene = Scene(
        label="Laptop",
        parts=(
            box("base", "base", (0, 0, 0.01), (0.3, 0.2, 0.02), (0.3, 0.3, 0.35)),
            box("lid/screen", "lid", (0, -0.1, 0.025), (0.3, 0.2, 0.01), (0.1, 0.1, 0.15)),
        ),
        links=(Link("base", ""), Link("lid", "lid", "lid")),
        joints=(joint("lid", "revolute", "base", "lid", translation(0, 0, 0.02), (-1, 0, 0), (0, 2.18)),),
    )
    return _posed(scene, {"lid": 1.83})


def cabinet() -> Scene:
    """A cabinet with a hinged door carrying a turning handle (nested joint),
    a sliding drawer with a knob on a fixed joint, and a translucent panel."""
    w, d, h = 0.8, 0.5, 1.0
    scene = Scene(
        label="Cabinet",
        parts=(
            box("cabinet/body", "base", (0, 0, h / 2), (w, d, h), (0.6, 0.45, 0.3)),
            box("cabinet/glass", "base", (0, 0.26, 0.8), (0.6, 0.02, 0.3), (0.7, 0.9, 1.0), 0.4),
            box("cabinet/door/panel", "cabinet/door", (0, -d / 2 - 0.01, 0.7), (w, 0.02, 0.6), (0.7, 0.5, 0.35)),
            cylinder(
                "cabinet/door/handle/grip",
                "cabinet/door/handle",
                (0.3, -d / 2 - 0.04, 0.7),
                0.01,
                0.12,
                (0.2, 0.2, 0.2),
            ),
            box("cabinet/drawer/tray", "cabinet/drawer", (0, 0, 0.2), (w - 0.04, d - 0.02, 0.25), (0.5, 0.4, 0.3)),
            box(
                "cabinet/drawer/knob/cap",
                "cabinet/drawer/knob",
                (0, -d / 2 - 0.02, 0.2),
                (0.06, 0.04, 0.03),
                (0.9, 0.1, 0.1),
            ),
        ),
        links=(
            Link("base", ""),
            Link("cabinet/door", "cabinet/door", "door"),
            Link("cabinet/door/handle", "cabinet/door/handle", "handle"),
            Link("cabinet/drawer", "cabinet/drawer", "drawer"),
            Link("cabinet/drawer/knob", "cabinet/drawer/knob", "knob"),
        ),
        joints=(
            # Hinge on the left front edge, opening outwards (towards -y) for positive angles.
            joint("door", "revolute", "base", "cabinet/door", translation(-w / 2, -d / 2, 0), (0, 0, -1), (0.0, 1.6)),
            # The handle turns about the y axis through its own centre: origin given in the door frame.
            joint(
                "handle",
                "revolute",
                "cabinet/door",
                "cabinet/door/handle",
                translation(w - 0.1, -0.04, 0.7),
                (0, 1, 0),
                (-0.5, 0.5),
            ),
            joint("drawer", "prismatic", "base", "cabinet/drawer", translation(0, 0, 0), (0, -1, 0), (0.0, 0.4)),
            joint("knob", "fixed", "cabinet/drawer", "cabinet/drawer/knob", translation(0, -0.27, 0.2), (0, 0, 1)),
        ),
    )
    # The joint origins above are in each parent's link frame at the zero pose; the
    # door frame is at (-w/2, -d/2, 0), so the handle's world position is
    # (-w/2 + w - 0.1, ...), matching where its grip was built.
    return _posed(scene, {"door": 0.4, "handle": 0.2, "drawer": 0.15})


def rotated_arm() -> Scene:
    """A link on a joint whose origin is rotated, with an oblique axis, and a
    continuous wheel on the tip (the case the reference's GLB gets wrong)."""
    rot = trimesh.transformations.euler_matrix(0.3, -0.5, 0.9, "sxyz")
    origin = rot.copy()
    origin[:3, 3] = (0.1, 0.2, 0.3)
    tip = trimesh.transformations.rotation_matrix(math.pi / 2, (1, 0, 0))
    tip[:3, 3] = (0.0, 0.0, 0.4)
    arm = trimesh.creation.box(extents=(0.05, 0.05, 0.4))
    arm.apply_translation((0, 0, 0.2))
    arm.apply_transform(origin)
    wheel = trimesh.creation.cylinder(radius=0.06, height=0.02, sections=32)
    wheel.apply_transform(origin @ tip)
    scene = Scene(
        label="Rotated arm",
        parts=(
            box("stand", "base", (0, 0, 0.05), (0.3, 0.3, 0.1), (0.4, 0.4, 0.4)),
            Part("arm/beam", "arm", arm.vertices, arm.faces, color=(0.9, 0.6, 0.1)),
            Part("arm/wheel/disc", "arm/wheel", wheel.vertices, wheel.faces, color=(0.1, 0.6, 0.9)),
        ),
        links=(Link("base", ""), Link("arm", "arm", "arm"), Link("arm/wheel", "arm/wheel", "wheel")),
        joints=(
            joint("arm", "revolute", "base", "arm", origin, (0.6, 0.0, 0.8), (-1.0, 1.0), path="arm"),
            joint("wheel", "continuous", "arm", "arm/wheel", tip, (0, 0, 1), None, path="arm/wheel"),
        ),
    )
    return _posed(scene, {"arm": 0.35, "wheel": -0.7})


def table(n_legs: int = 4) -> Scene:
    """A static, single-link table: a top and legs under a ``table`` container."""
    parts = [box("table/top", "base", (0, 0, 0.72), (1.2, 0.7, 0.04), (0.7, 0.5, 0.3))]
    for i in range(n_legs):
        x = -0.55 + 1.1 * (i % 2)
        y = -0.3 + 0.6 * (i // 2 % 2)
        parts.append(box(f"table/leg_{i + 1}", "base", (x, y, 0.35), (0.05, 0.05, 0.7), (0.3, 0.3, 0.3)))
    return Scene(label="Table", parts=tuple(parts))


HAND_BUILT = {"laptop": laptop, "cabinet": cabinet, "rotated_arm": rotated_arm, "table": table}


def _evaluated(make):
    def build() -> Scene:
        from adsl.evaluate import evaluate

        return evaluate(make())

    build.__name__ = make.__name__
    return build


def _dsl_cases() -> dict:
    import _export_programs as programs

    cases = {f"dsl_{name}": _evaluated(make) for name, make in programs.ARTICULATED.items()}
    cases["dsl_table_with_books"] = _evaluated(programs.table_with_books)
    return cases


# Every case the exporter tests run: hand-built Scenes and evaluated aDSL programs.
ALL = {**HAND_BUILT, **_dsl_cases()}
ARTICULATED = ["laptop", "cabinet", "rotated_arm", "dsl_laptop", "dsl_cabinet", "dsl_tilted_flap"]
