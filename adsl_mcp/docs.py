"""The texts handed to agents: DSL reference, worked example, example programs."""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "reference",
    "example",
    "shapes",
    "example_names",
    "example_source",
    "examples_dir",
    "REFERENCE_URI",
    "EXAMPLE_URI",
    "SHAPES_URI",
]

REFERENCE_URI = "adsl://docs/reference"
EXAMPLE_URI = "adsl://docs/example"
SHAPES_URI = "adsl://docs/shapes"


def _adsl_docs() -> Path:
    import adsl

    return Path(adsl.__file__).parent / "docs"


def _read_doc(name: str) -> str:
    path = _adsl_docs() / name
    if not path.exists():
        raise FileNotFoundError(f"the aDSL package has no docs/{name} (incomplete install?)")
    return path.read_text("utf-8")


def reference() -> str:
    return _read_doc("reference.md")


def example() -> str:
    return _read_doc("example.md")


def shapes() -> str:
    """Profiles and profile solids (extrude, revolve, loft, sweep, hull), with examples."""
    return _read_doc("shapes.md")


def examples_dir() -> Path:
    """Example programs: ``adsl_mcp/examples`` (a link to the repo's ``examples/``)."""
    return Path(__file__).parent / "examples"


def example_names() -> list[str]:
    d = examples_dir()
    if not d.is_dir():
        return []
    return sorted(p.stem for p in d.glob("*.py") if not p.name.startswith("_"))


def example_source(name: str) -> str:
    """The program text of example ``name`` (with or without ``.py``)."""
    stem = name[:-3] if name.endswith(".py") else name
    names = example_names()
    if stem not in names:
        import difflib

        close = difflib.get_close_matches(stem, names, n=3)
        hint = f" Did you mean {', '.join(close)}?" if close else ""
        raise KeyError(f"no example named {name!r}.{hint} Examples are: {', '.join(names) or 'none'}")
    return (examples_dir() / f"{stem}.py").read_text("utf-8")
