"""The README's program runs and is what it claims: a desk that passes the default checks."""

import re
from pathlib import Path

from adsl.checks import default_checks
from adsl.evaluate import evaluate

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_program_builds_a_clean_desk():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README shows at least one program"
    for block in blocks:
        namespace: dict = {}
        exec(compile(block, "README.md", "exec"), namespace)  # our own file, not untrusted input
        scene = evaluate(namespace["scene"])
        report = default_checks(scene)
        assert report.passed, report.summary
        assert sorted(p.path for p in scene.parts) == ["leg_1", "leg_2", "leg_3", "leg_4", "top"]
