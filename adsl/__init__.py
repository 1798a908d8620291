"""aDSL: a relational 3D modelling language for agents.

``from adsl import *`` gives the whole modelling API (the same names as
``from adsl.core import *``). Rendering, checking and exporting live in their
own modules and are loaded on first use, so importing the language stays
cheap inside the sandbox.
"""

from adsl.core import *  # noqa: F403
from adsl.core import __all__ as _core_all

# name -> module that defines it; imported lazily by __getattr__.
_LAZY = {
    "render_views": "adsl.render",
    "compose_grid": "adsl.render",
    "save_views": "adsl.render",
    "to_png": "adsl.render",
    "check_constraints": "adsl.checks",
    "default_checks": "adsl.checks",
    "constraint_schema": "adsl.checks",
    "evaluate": "adsl.evaluate",
}

# The lazy names stay out of __all__: a star-import would otherwise load the
# renderer and the checker into every sandboxed program. adsl.__all__ is
# exactly adsl.core.__all__ (tests/test_structure.py says so).
__all__ = list(_core_all)


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'adsl' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
