"""What a batch is made of: prompts (``create``) or programs (``run``), read from disk.

Prompts come as JSONL, one ``{"id", "request", "image"?, "articulated"?}`` per
line. Programs come as a folder of ``*.py`` files (the id is the file's stem)
or as JSONL of ``{"id", "source"}`` or ``{"id", "path"}``. Ids name the
item's folder in the dataset, so they are short, unique and path-safe.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

__all__ = ["BatchInputError", "Item", "Mode", "load_items"]

Mode = Literal["create", "run"]
ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$"
_ID = re.compile(ID_PATTERN)


class BatchInputError(ValueError):
    """The input file or folder cannot be read as a batch; the message says where and how to fix it."""


class Item(BaseModel):
    """One unit of work: a prompt for the agent loop, or a program to run."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(pattern=ID_PATTERN, description="folder name in the dataset")
    request: str | None = Field(None, min_length=1, max_length=20_000)  # create
    image: str | None = None  # create: a file path (relative to the input file) or a data: URL
    articulated: bool = False  # create
    source: str | None = None  # run: the program text
    path: str | None = None  # run: where the program came from (informational)


def load_items(source: Path, mode: Mode, *, outside_paths: bool = False) -> list[Item]:
    """The items of ``source`` for ``mode``, in input order.

    A line's ``path`` or ``image`` must lie in the input file's folder (after
    links), unless ``outside_paths``: a dataset is made to be shared, and a line
    naming ``/etc/...`` or ``../..`` would copy that file into it.

    Raises:
        BatchInputError: unreadable input, a bad line, a duplicate id, or nothing to do.
    """
    source = Path(source)
    if mode == "run" and source.is_dir():
        items = [
            Item(id=_folder_id(p), source=p.read_text("utf-8"), path=str(p))
            for p in sorted(source.glob("*.py"))
            if not p.name.startswith("_")
        ]
    elif source.is_file():
        items = list(_jsonl_items(source, mode, outside_paths))
    else:
        raise BatchInputError(
            f"INPUT {str(source)!r} does not exist; give a JSONL file"
            + (" or a folder of .py programs" if mode == "run" else " of prompts")
        )
    if not items:
        raise BatchInputError(f"INPUT {str(source)!r} holds no items for --mode {mode}")
    seen: dict[str, int] = {}
    for n, item in enumerate(items, 1):
        if item.id in seen:
            raise BatchInputError(
                f"INPUT {str(source)!r}: id {item.id!r} of item {n} repeats item {seen[item.id]}; "
                "ids name the output folders, so each must be unique"
            )
        seen[item.id] = n
    return items


def _folder_id(path: Path) -> str:
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", path.stem).strip("._-") or "program"
    return stem[:100]


def _jsonl_items(path: Path, mode: Mode, outside_paths: bool = False):
    try:
        lines = path.read_text("utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise BatchInputError(f"INPUT {str(path)!r} cannot be read: {exc}") from None
    for number, line in enumerate(lines, 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        where = f"{path}:{number}"
        try:
            data = json.loads(line)
        except json.JSONDecodeError as exc:
            raise BatchInputError(f"{where}: not JSON ({exc.msg} at column {exc.colno})") from None
        except RecursionError:
            raise BatchInputError(f"{where}: the JSON is nested too deeply; an item is one flat object") from None
        if not isinstance(data, dict):
            raise BatchInputError(f"{where}: each line must be a JSON object, got {type(data).__name__}")
        yield _item(data, mode, where, path.parent, outside_paths)


def _inside(base: Path, name: object, where: str, what: str, outside_paths: bool) -> Path:
    """``name`` (relative to ``base``, or absolute) as a path, refused outside ``base`` unless allowed."""
    if not isinstance(name, str):
        raise BatchInputError(f"{where}: {what} must be a string path, got {type(name).__name__}")
    path = Path(name) if Path(name).is_absolute() else base / name
    if not outside_paths and not path.resolve().is_relative_to(base.resolve()):
        raise BatchInputError(
            f"{where}: {what} {name!r} is outside the input file's folder {str(base)!r}; "
            "move it there, or pass --outside-paths to read it anyway"
        )
    return path


def _item(data: dict, mode: Mode, where: str, base: Path, outside_paths: bool = False) -> Item:
    if not _ID.match(str(data.get("id", ""))):
        raise BatchInputError(
            f"{where}: id {data.get('id')!r} must be 1-100 characters of letters, digits, "
            "'.', '_' or '-', starting with a letter or digit"
        )
    if mode == "create":
        if "request" not in data:
            raise BatchInputError(f'{where}: a create item needs "request" (the object to build)')
        image = data.get("image")
        if isinstance(image, str) and not image.startswith("data:"):
            data = {**data, "image": str(_inside(base, image, where, "image", outside_paths))}
    else:
        if "source" not in data and "path" in data:
            program = _inside(base, data["path"], where, "path", outside_paths)
            try:
                data = {**data, "source": program.read_text("utf-8")}
            except OSError as exc:
                raise BatchInputError(f"{where}: program {data['path']!r} cannot be read: {exc}") from None
        if not isinstance(data.get("source"), str):
            raise BatchInputError(f'{where}: a run item needs "source" (program text) or "path" (a .py file)')
    try:
        return Item.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        field = ".".join(str(p) for p in first["loc"]) or "item"
        raise BatchInputError(f"{where}: {field}: {first['msg']}") from None
