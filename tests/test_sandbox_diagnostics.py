"""Error reports an agent reads: type, message, line, code, hint, traceback."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sandbox_helpers import require_layers

import adsl
from adsl.suggestions import signature_of
from adsl_mcp.sandbox import ProgramError, Sandbox, SandboxConfig

# slow: programs through a live sandbox
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def sandbox():
    with Sandbox(SandboxConfig(timeout=3, workers=2, max_output=64 * 1024)) as sb:
        require_layers(sb)
        yield sb


def sig(name: str) -> str:
    """The signature text the hints use, from the live DSL (not a copy)."""
    return signature_of(getattr(adsl, name), name)


def in_process_error(expression: str) -> str:
    """The DSL's own message for a bad call, raised here in process."""
    try:
        eval(expression, {name: getattr(adsl, name) for name in adsl.__all__})  # as `from adsl import *`
    except (TypeError, ValueError) as exc:
        return str(exc)
    raise AssertionError(f"{expression} did not fail")


def error_of(sandbox, source: str, **kw) -> ProgramError:
    result = sandbox.run(source, **kw)
    assert not result.ok and result.scene is None
    assert isinstance(result.error, ProgramError)
    return result.error


def test_success_returns_a_scene_and_stdout(sandbox):
    r = sandbox.run("from adsl import *\nprint('hello', 1 + 1)\nscene = cube((1, 2, 3))\n")
    assert r.ok and r.error is None
    assert r.stdout == "hello 2\n"
    assert r.scene.triangle_count == 12
    assert r.scene.bounds.tolist() == [[-0.5, -1.0, -1.5], [0.5, 1.0, 1.5]]
    assert {"supervisor", "zygote", "rlimits", "landlock", "seccomp", "python-guard"} <= set(r.layers)


def test_core_star_import_and_allowed_modules(sandbox):
    src = (
        "from adsl.core import *\nimport numpy as np, math, random, itertools, functools, dataclasses\n"
        "import typing, collections, copy, enum\n"
        "@dataclasses.dataclass\nclass Spec:\n    n: int = 3\n"
        "parts = [translate_shape(cube(0.1), (i * 0.2, 0, 0)) for i in range(Spec().n)]\n"
        "scene = concat_shapes(parts)\n"
    )
    r = sandbox.run(src)
    assert r.ok, r.error
    assert len(r.scene.parts) == 3


def test_unknown_dsl_name_suggests_the_closest(sandbox):
    e = error_of(sandbox, "from adsl import *\na = cube(1)\nb = cube(1)\nscene = align_anchorz(a, b, anchor='top')\n")
    assert e.type == "NameError"
    assert e.message == "name 'align_anchorz' is not defined"
    assert (e.line, e.code) == (4, "scene = align_anchorz(a, b, anchor='top')")
    assert e.hint.startswith(f"Did you mean `align_anchors`? Its signature is {sig('align_anchors')}.")


@pytest.mark.parametrize("name, stand_in, advice", [
    ("Donut", "Torus", "Torus(major_radius, minor_radius"), ("Ring", "Torus", "Tube"),
    ("Pyramid", "Cone", "Cone(r, 0, height=h)"), ("Pill", "Capsule", "Capsule(radius, height=h)"),
    ("Wedge", "Cube", "rotate_shape"), ("Box", "Cube", "full edge lengths"), ("Ball", "Sphere", "Sphere(radius"),
    ("Annulus", "Tube", "Tube(outer_radius, inner_radius"), ("Washer", "Tube", "Tube("),
    ("Disc", "Cylinder", "thin cylinder"),
    ("Disk", "Cylinder", "thin cylinder"), ("Plane", "Cube", "thin box"), ("Frustum", "Cone", "radius_top"),
    ("donut", "Torus", "Torus("),  # lower case too, when it is called like a constructor
])  # fmt: skip
def test_a_shape_adsl_lacks_gets_its_primitives_and_a_stand_in(sandbox, name, stand_in, advice):
    e = error_of(sandbox, f"from adsl import *\nshade = {name}(0.1, height=0.2)\nscene = shade\n")
    assert e.type == "NameError" and e.line == 2
    assert e.hint.startswith(
        f"aDSL has no `{name}`; its primitives are Cube, Sphere, Cylinder, Cone, RoundedCube, Torus, Capsule, Tube "
        "(also in lower case). "
    )
    assert advice in e.hint and "`None`" not in e.hint
    if stand_in:
        assert e.hint.endswith(f" {stand_in}'s signature is {sig(stand_in)}.")


@pytest.mark.parametrize("name, ours", [
    ("linear_extrude", "extrude"), ("rotate_extrude", "revolve"), ("lathe", "revolve"), ("Revolve", "revolve"),
    ("Pipe", "sweep"), ("Sweep", "sweep"), ("Loft", "loft"), ("convex_hull", "hull"), ("polygon", "Polygon"),
    ("bezier", "spline_points"), ("Extrude", "extrude"), ("apply_texture", "set_texture"), ("Sticker", "decal"),
    ("imread", "picture"),
])  # fmt: skip
def test_other_tools_profile_names_point_at_ours(sandbox, name, ours):
    e = error_of(sandbox, f"from adsl import *\nshape = {name}([(0, 0), (1, 0), (0, 1)], 1)\nscene = shape\n")
    assert e.type == "NameError" and e.line == 2
    assert e.hint.startswith(f"aDSL has no `{name}`; use `{ours}`: ")
    assert e.hint.endswith(f" Its signature is {sig(ours)}.")


def test_a_shape_word_yields_to_the_programs_own_names(sandbox):
    # the program's own near-miss comes first, and a lower-case variable is not taken for a shape call
    e = error_of(sandbox, "from adsl import *\nBoxes = [cube(1)]\nscene = Box\n")
    assert e.hint.startswith("Did you mean `Boxes`?")
    e = error_of(sandbox, "from adsl import *\nscene = translate_shape(plate, (1, 0, 0))\n")
    assert e.type == "NameError" and not e.hint.startswith("aDSL has no")


def test_missing_numpy_import(sandbox):
    e = error_of(sandbox, "x = np.zeros(3)\n")
    assert e.type == "NameError"
    assert e.hint == "add `import numpy as np` at the top of the program"


def test_bad_keyword_shows_the_signature(sandbox):
    e = error_of(sandbox, "from adsl import *\nscene = cube((1, 1, 1), colour=(1, 0, 0))\n")
    assert e.type == "TypeError"
    assert e.message == in_process_error("cube((1, 1, 1), colour=(1, 0, 0))")
    assert e.line == 2
    assert e.hint == f"Did you mean `color=`? The signature is {sig(adsl.cube.__name__)}."
    assert "color" in e.hint


def test_wrong_arity_of_a_user_class(sandbox):
    src = "from adsl import *\nclass Shelf(Asset):\n    def __init__(self, width):\n        super().__init__(label='Shelf')\nscene = Shelf(1, 2)\n"
    e = error_of(sandbox, src)
    assert e.message == "Shelf.__init__() takes 2 positional arguments but 3 were given"
    assert e.hint == "The signature is Shelf(width)."
    assert e.line == 5


def test_dsl_validation_error_names_call_and_range(sandbox):
    e = error_of(sandbox, "from adsl import *\nscene = cube((-1, 1, 1))\n")
    assert e.type == "DslArgumentError"
    assert e.message == in_process_error("cube((-1, 1, 1))")
    assert "scale" in e.message and "-1" in e.message
    assert (e.line, e.code) == (2, "scene = cube((-1, 1, 1))")
    assert e.hint.startswith(
        "the arguments passed to `cube` at line 2 were rejected; change the argument the message names"
    )
    assert e.hint.endswith(f"Signature: {sig('cube')}")


def test_traceback_is_trimmed_to_user_frames(sandbox):
    src = "from adsl import *\n\ndef leg():\n    return cube((0.1, 0.1, -0.7))\n\nscene = leg()\n"
    e = error_of(sandbox, src)
    assert e.line == 4 and e.code == "return cube((0.1, 0.1, -0.7))"
    lines = e.traceback.splitlines()
    assert lines[0] == "Traceback (most recent call last):"
    assert lines[1] == '  File "program.py", line 6, in <module>'
    assert '  File "program.py", line 4, in leg' in lines
    assert any(ln.startswith("  [") and ln.endswith("frame(s) inside adsl omitted]") for ln in lines)
    assert "site-packages" not in e.traceback and "/adsl/" not in e.traceback


def test_attribute_typo_on_numpy(sandbox):
    e = error_of(sandbox, "import numpy as np\nx = np.zeroes(3)\n")
    assert e.type == "AttributeError"
    assert e.message == "module 'numpy' has no attribute 'zeroes'"
    assert e.hint.startswith("Did you mean `.zeros`?")


def test_syntax_error(sandbox):
    e = error_of(sandbox, "from adsl import *\nscene = cube((1, 1, 1)\n")
    assert e.type == "SyntaxError"
    assert e.message == "'(' was never closed"
    assert (e.line, e.code) == (2, "scene = cube((1, 1, 1)")
    assert (
        e.hint
        == "the program is not valid Python near line 2 (column 13); check brackets, quotes, colons and indentation"
    )


def test_missing_scene(sandbox):
    e = error_of(sandbox, "from adsl import *\nclass Lamp(Asset):\n    pass\nlamp = Lamp()\n")
    assert error_of(sandbox, "from adsl import *\nx = 1\n").hint.startswith(
        "end the program with a top-level assignment such as `scene = MyAsset()`"
    )
    assert "such as `scene = Lamp()`" in error_of(sandbox, "from adsl import *\nclass Lamp(Asset):\n    pass\n").hint
    # an Asset built under another name is named in the hint
    assert error_of(sandbox, "from adsl import *\nx = cube(1)\n").hint.startswith(
        "end the program with a top-level assignment such as `scene = x`"
    )
    assert e.type == "MissingScene"
    assert e.message == "the program finished without setting a module-level variable `scene`"
    assert (
        e.hint
        == "end the program with a top-level assignment such as `scene = lamp` (not inside a function or an `if __name__ == ...` block)"
    )


@pytest.mark.parametrize(
    "value, hint",
    [
        ("[1, 2]", "`scene` is a list; attach the parts to one Asset (attach_part) and assign that Asset"),
        ("None", "`scene` is None; did a function forget to `return` its asset?"),
        ("Asset", "`scene` is the class `Asset` itself; instantiate it: `scene = Asset()`"),
        ("42", "assign an Asset: an instance of your Asset subclass or a DSL shape such as `cube(...)`"),
    ],
)
def test_scene_not_an_asset(sandbox, value, hint):
    e = error_of(sandbox, f"from adsl import *\nscene = {value}\n")
    assert e.type == "NotAnAsset"
    assert e.message.startswith("`scene` must be an aDSL Asset, but it is a ")
    assert e.hint == hint


def test_blocked_import(sandbox):
    e = error_of(sandbox, "import os\n")
    assert e.type == "ImportError"
    assert e.message.startswith("import of 'os' is not allowed in aDSL programs; allowed modules: abc, adsl, ")
    assert e.hint == "remove this import; everything needed comes from `from adsl import *` and numpy"
    assert (e.line, e.code) == (1, "import os")


def test_file_access(sandbox):
    e = error_of(sandbox, "data = open('/etc/hostname').read()\n")
    assert e.type == "SandboxViolation"
    assert e.message == "aDSL programs cannot read or write files: build the geometry in code and assign it to `scene`."


def test_timeout_names_the_line(sandbox):
    e = error_of(sandbox, "x = 0\nwhile True:\n    x += 1\n", timeout=1)
    assert e.type == "Timeout"
    assert e.message.startswith("the program ran longer than its 1 s time limit and was stopped; it was at line ")
    assert e.line in (2, 3)
    assert e.hint == "look for a loop that never ends, or do less work (fewer parts, fewer segments, smaller arrays)"


def test_timeout_inside_bare_except_is_killed(sandbox):
    e = error_of(
        sandbox,
        "while True:\n    try:\n        while True:\n            pass\n    except:\n        pass\n",
        timeout=1,
    )
    assert e.type == "Timeout"


def test_memory_limit(sandbox):
    e = error_of(sandbox, "import numpy as np\nx = np.ones(10**9)\n")
    assert e.type == "MemoryLimit"
    assert e.message == (
        "the program needed more memory than the 2 GiB limit (Unable to allocate 7.45 GiB "
        "for an array with shape (1000000000,) and data type float64)"
    )
    assert e.line == 2


def test_recursion(sandbox):
    e = error_of(sandbox, "def grow(n):\n    return grow(n + 1)\ngrow(0)\n")
    assert e.type == "RecursionError"
    assert e.message == "maximum recursion depth exceeded in `grow`"
    assert e.hint == "a function keeps calling itself; give it a stopping case or use a loop"
    assert "[Previous line repeated" in e.traceback


def test_output_limit(sandbox):
    r = sandbox.run("while True:\n    print('spam' * 100)\n")
    assert r.error.type == "OutputLimit"
    assert r.error.message == "the program printed more than 65536 bytes and was stopped"
    assert r.stdout.startswith("spam")
    assert r.stdout.endswith("\n[output truncated: the program printed more than 65536 bytes]")


def test_system_exit(sandbox):
    e = error_of(sandbox, "raise SystemExit(2)\n")
    assert e.type == "SystemExit"
    assert e.message == "the program called exit(2) before it finished"
    assert e.hint == "remove the exit call: the sandbox reads the module-level `scene` when the program ends"


def test_exit_builtin(sandbox):
    e = error_of(sandbox, "exit()\n")
    assert e.type == "SystemExit"


def test_triangle_limit():
    with Sandbox(SandboxConfig(timeout=3, workers=1, max_triangles=100)) as sb:
        r = sb.run("from adsl import *\nscene = sphere(1.0)\n")
    assert r.error.type == "TriangleLimit"
    assert r.error.message.endswith("triangles, more than the limit of 100")


def test_stdout_survives_an_error(sandbox):
    r = sandbox.run("print('step 1')\nraise ValueError('bad width 3')\n")
    assert r.stdout == "step 1\n"
    assert r.error.type == "ValueError" and r.error.message == "bad width 3" and r.error.line == 2


EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_examples_give_the_same_scene_as_in_process(sandbox, path):
    from adsl.evaluate import evaluate

    source = path.read_text()
    namespace: dict = {"__name__": "__main__"}
    exec(compile(source, str(path), "exec"), namespace)
    expected = evaluate(namespace["scene"])
    r = sandbox.run(source, timeout=20)
    assert r.ok, r.error
    assert r.scene.paths == expected.paths
    assert [j.name for j in r.scene.joints] == [j.name for j in expected.joints]
    assert np.allclose(r.scene.bounds, expected.bounds)
    assert r.scene.triangle_count == expected.triangle_count


def test_method_style_call_points_to_the_dsl_function(sandbox):
    e = error_of(sandbox, "from adsl import *\nscene = cube(1).translate((1, 0, 0))\n")
    assert e.type == "AttributeError"
    assert e.hint == (
        "aDSL operations are functions, not methods: use `translate_shape(...)`; "
        f"its signature is {sig('translate_shape')}"
    )


def test_asset_method_rejection_names_the_method(sandbox):
    src = "from adsl import *\na = Asset(label='a')\na.attach_part('x', cube(1))\na.attach_part('x', cube(1))\n"
    e = error_of(sandbox, src)
    assert e.line == 4
    assert e.hint.startswith("the arguments passed to `attach_part` at line 4 were rejected")
    assert e.hint.endswith(f"Signature: {signature_of(adsl.Asset.attach_part, 'attach_part')}")
    assert "Signature: attach_part(name" in e.hint
