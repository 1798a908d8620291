"""A version whose scene equals an already rendered one reuses its views."""

from __future__ import annotations

import os

import pytest

# slow: renders through a real App
pytestmark = pytest.mark.slow

PROGRAM = """from adsl import *
box = Asset("box")
box.attach_part("body", Cube(({w}, 0.2, 0.1), center=(0, 0, 0.05), color=(0.2, 0.5, 0.8)))
scene = box
"""


def test_unchanged_geometry_gets_the_same_views_without_rendering(app):
    first = app.run(PROGRAM.format(w=0.3))
    a = app.render(first.record.asset_id, first.record.version, size=64, views=2)
    again = app.run(PROGRAM.format(w=0.3) + "print('same box')\n", asset_id=first.record.asset_id)
    b = app.render(again.record.asset_id, again.record.version, size=64, views=2)
    assert b.files[0].parent != a.files[0].parent  # stored in the new version's own folder
    assert [p.read_bytes() for p in b.files] == [p.read_bytes() for p in a.files]
    assert b.composite.read_bytes() == a.composite.read_bytes()
    assert (b.azimuths, b.legend, b.key) == (a.azimuths, a.legend, a.key)
    assert os.path.samefile(b.files[0], a.files[0])  # linked, not rendered again


def test_changed_geometry_is_rendered_afresh(app):
    first = app.run(PROGRAM.format(w=0.3))
    a = app.render(first.record.asset_id, first.record.version, size=64, views=2)
    wider = app.run(PROGRAM.format(w=0.5), asset_id=first.record.asset_id)
    b = app.render(wider.record.asset_id, wider.record.version, size=64, views=2)
    assert not os.path.samefile(b.files[0], a.files[0])
    assert b.files[0].read_bytes() != a.files[0].read_bytes()


def test_other_render_settings_are_not_reused(app):
    first = app.run(PROGRAM.format(w=0.4))
    shaded = app.render(first.record.asset_id, first.record.version, size=64, views=2)
    again = app.run(PROGRAM.format(w=0.4), asset_id=first.record.asset_id)
    parts = app.render(again.record.asset_id, again.record.version, size=64, views=2, mode="parts")
    assert parts.legend and not shaded.legend
    assert not os.path.samefile(parts.files[0], shaded.files[0])
