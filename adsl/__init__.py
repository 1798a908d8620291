"""aDSL: a relational 3D modelling language for agents.

``from adsl import *`` gives the whole modelling API (the same names as
``from adsl.core import *``). Rendering, checking and exporting live in their
own modules and are loaded on first use, so importing the language stays
cheap inside the sandbox.
"""

import functools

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



def __getattr__(name):
    """The modelling API is loaded on first use: ``import adsl.scene`` (a
    trusted process decoding a scene) must not pay for the geometry kernel.
    ``__all__`` is ``adsl.core.__all__`` exactly, so ``from adsl import *``
    loads the language and nothing else (tests/test_structure.py)."""
    import importlib

    module = _LAZY.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module), name)
        globals()[name] = value
        return value
    if name.startswith("__") and name != "__all__":
        raise AttributeError(f"module 'adsl' has no attribute {name!r}")
    if "Asset" not in globals() and name not in _submodules():
        # The whole API at once: later names are plain module attributes.
        core = importlib.import_module("adsl.core")
        globals().update({n: getattr(core, n) for n in core.__all__}, __all__=list(core.__all__))
    if name in globals():
        return globals()[name]
    # not an API name; a submodule (`from adsl import derived`) is then imported by the caller
    raise AttributeError(f"module 'adsl' has no attribute {name!r}")


@functools.cache
def _submodules() -> frozenset[str]:
    import pkgutil

    return frozenset(m.name for m in pkgutil.iter_modules(__path__))


def __dir__():
    return sorted(set(globals()) | set(__getattr__("__all__")) | set(_LAZY))
