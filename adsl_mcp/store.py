"""The asset store: versioned aDSL programs and their artifacts on disk.

Layout under the workspace directory::

    index.sqlite                      assets and versions (WAL mode)
    assets/<asset_id>/v<n>/           one immutable version
        program.py                    the program text (always present)
        scene.adsl                    the evaluated Scene (ok versions)
        report.json                   default-check report (ok versions)
        run.json                      stdout, error, timings
        views/, exports/              derived artifacts, written on demand
    assets/<asset_id>/<file>          asset-level files (the agents' trace.json,
                                      reference images), see write_files
    staging/                          half-written versions (safe to delete)

Crash safety: a version's files are written into ``staging/`` first, the
directory is renamed into place, and only then is its row committed. A
process killed at any moment leaves either no row (and at most an orphan
directory, reclaimed by the next writer) or a row whose files all exist.
Writers serialise on SQLite's write lock (``BEGIN IMMEDIATE``), which works
across threads and processes alike.
"""

from __future__ import annotations

import difflib
import fcntl
import json
import logging
import os
import re
import secrets
import shutil
import sqlite3
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from adsl.atomic import atomic_write
from adsl_mcp.errors import UserError

__all__ = [
    "Store",
    "AssetRecord",
    "VersionRecord",
    "StoreError",
    "UnknownAssetError",
    "UnknownVersionError",
    "ASSET_ID_PATTERN",
    "default_workspace",
    "atomic_write",
]

ASSET_ID_PATTERN = r"^[a-z0-9][a-z0-9_-]{0,63}$"
_ASSET_ID_RE = re.compile(ASSET_ID_PATTERN)
_SCHEMA_VERSION = 1
_VERSION_DIR = re.compile(r"^v\d+$")
_ASSET_LOCK = ".lock"  # the asset-level files' lock (flock), in the asset's directory
log = logging.getLogger("adsl_mcp.store")
# Told of every version this Store object commits: (the new version, whether it made a new asset).
VersionListener = Callable[["VersionRecord", bool], None]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS assets (
    id TEXT PRIMARY KEY,
    name TEXT NOT NULL,
    created REAL NOT NULL,
    updated REAL NOT NULL,
    latest INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS versions (
    asset_id TEXT NOT NULL REFERENCES assets(id),
    n INTEGER NOT NULL,
    parent INTEGER,
    created REAL NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    error_type TEXT,
    error_message TEXT,
    checks_passed INTEGER,
    check_summary TEXT,
    seconds REAL NOT NULL DEFAULT 0,
    parts INTEGER NOT NULL DEFAULT 0,
    triangles INTEGER NOT NULL DEFAULT 0,
    source_sha TEXT NOT NULL,
    PRIMARY KEY (asset_id, n)
);
"""


class StoreError(Exception):
    """Base class of store failures; the message says what to do."""


class UnknownAssetError(StoreError, UserError, KeyError):
    def __str__(self) -> str:  # KeyError would repr() the message
        return self.args[0] if self.args else "unknown asset"


class UnknownVersionError(StoreError, UserError, KeyError):
    def __str__(self) -> str:
        return self.args[0] if self.args else "unknown version"


@dataclass(frozen=True)
class VersionRecord:
    """One immutable version of an asset."""

    asset_id: str
    version: int
    parent: int | None
    created: float
    status: str  # "ok" | "failed"
    error_type: str | None
    error_message: str | None
    checks_passed: bool | None
    check_summary: str | None
    seconds: float
    parts: int
    triangles: int
    source_sha: str

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class AssetRecord:
    """An asset: a name and a chain of versions."""

    asset_id: str
    name: str
    created: float
    updated: float
    latest: int
    latest_status: str = "ok"
    versions: int = field(default=0)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def default_workspace() -> Path:
    """``$ADSL_MCP_HOME`` if set, else the per-user data directory."""
    env = os.environ.get("ADSL_MCP_HOME")
    if env:
        return Path(env).expanduser()
    import platformdirs

    return Path(platformdirs.user_data_dir("adsl-mcp", appauthor=False))


def _slug(name: str) -> str:
    s = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
    return (s or "asset")[:40].rstrip("-") or "asset"


def _sha(text: str) -> str:
    import hashlib

    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


class Store:
    """Versioned assets under one workspace directory (safe across processes)."""

    def __init__(self, root: str | os.PathLike | None = None):
        self.root = Path(root).expanduser() if root is not None else default_workspace()
        self.root.mkdir(parents=True, exist_ok=True)
        (self.root / "assets").mkdir(exist_ok=True)
        (self.root / "staging").mkdir(exist_ok=True)
        self.index_path = self.root / "index.sqlite"
        self._local = threading.local()
        self._listeners: list[VersionListener] = []
        self._sweep_staging()
        with self._connect() as db:
            db.execute("PRAGMA journal_mode=WAL")
            db.executescript(_SCHEMA)
            db.execute("INSERT OR IGNORE INTO meta(key, value) VALUES ('schema', ?)", (str(_SCHEMA_VERSION),))

    # -- connections -----------------------------------------------------
    def _connect(self) -> _Borrowed:
        """This thread's connection (opened once per thread and process).

        Connections are kept rather than closed: closing the last one in WAL
        mode checkpoints and deletes the log, which made every write several
        times slower. A forked child opens its own (SQLite handles must not
        cross ``fork``).
        """
        db = getattr(self._local, "db", None)
        if db is None or self._local.pid != os.getpid():
            db = sqlite3.connect(self.index_path, timeout=60.0, isolation_level=None, check_same_thread=False)
            db.row_factory = sqlite3.Row
            db.execute("PRAGMA busy_timeout=60000")
            db.execute("PRAGMA synchronous=NORMAL")
            self._local.db, self._local.pid = db, os.getpid()
        return _Borrowed(db)

    def _sweep_staging(self, older_than: float = 3600.0) -> None:
        """Drop staging directories left by writers that died long ago."""
        cutoff = time.time() - older_than
        for entry in (self.root / "staging").iterdir():
            try:
                if entry.stat().st_mtime < cutoff:
                    shutil.rmtree(entry, ignore_errors=True)
            except FileNotFoundError:
                pass

    # -- change listeners ----------------------------------------------
    def add_listener(self, listener: VersionListener) -> Callable[[], None]:
        """Call ``listener(record, new_asset)`` after each version this object
        stores (in the writing thread; a listener that raises is logged and the
        write stands). Returns the call that removes it. Versions another
        process writes into the same workspace are not seen."""
        self._listeners.append(listener)

        def remove() -> None:
            if listener in self._listeners:
                self._listeners.remove(listener)

        return remove

    def _announce(self, record: VersionRecord, new_asset: bool) -> None:
        for listener in list(self._listeners):
            try:
                listener(record, new_asset)
            except Exception:
                log.exception("a version listener failed for %s v%d", record.asset_id, record.version)

    # -- paths -----------------------------------------------------------
    def asset_dir(self, asset_id: str) -> Path:
        return self.root / "assets" / asset_id

    def version_dir(self, asset_id: str, version: int) -> Path:
        return self.asset_dir(asset_id) / f"v{version}"

    # -- writing ---------------------------------------------------------
    def add_version(
        self,
        source: str,
        *,
        asset_id: str | None = None,
        name: str | None = None,
        parent: int | None = None,
        status: str = "ok",
        files: dict[str, bytes | str] | None = None,
        error_type: str | None = None,
        error_message: str | None = None,
        checks_passed: bool | None = None,
        check_summary: str | None = None,
        seconds: float = 0.0,
        parts: int = 0,
        triangles: int = 0,
    ) -> VersionRecord:
        """Store ``source`` (plus ``files``, relative path -> content) as a new version.

        With ``asset_id=None`` a new asset is created (its id derived from
        ``name``). ``parent`` defaults to the asset's latest version.
        """
        if status not in ("ok", "failed"):
            raise ValueError(f"status must be 'ok' or 'failed', got {status!r}")
        if asset_id is not None:
            self.get_asset(asset_id)  # clear error before any work
        stage = Path(tempfile.mkdtemp(dir=self.root / "staging", prefix="v-"))
        try:
            atomic_write(stage / "program.py", source)
            for rel, data in (files or {}).items():
                atomic_write(stage / _safe_rel(rel), data)
            return self._commit(
                stage,
                source,
                asset_id=asset_id,
                name=name,
                parent=parent,
                status=status,
                error_type=error_type,
                error_message=error_message,
                checks_passed=checks_passed,
                check_summary=check_summary,
                seconds=seconds,
                parts=parts,
                triangles=triangles,
            )
        finally:
            if stage.exists():
                shutil.rmtree(stage, ignore_errors=True)

    def _commit(self, stage: Path, source: str, *, asset_id, name, parent, status, **row) -> VersionRecord:
        now = time.time()
        with self._connect() as db:
            db.execute("BEGIN IMMEDIATE")  # the cross-process write lock
            try:
                if asset_id is None:
                    asset_id = self._new_id(db, name or "asset")
                    n, parent = 1, None
                    db.execute(
                        "INSERT INTO assets(id, name, created, updated, latest) VALUES (?, ?, ?, ?, 0)",
                        (asset_id, name or asset_id, now, now),
                    )
                else:
                    latest = db.execute("SELECT latest FROM assets WHERE id=?", (asset_id,)).fetchone()
                    if latest is None:
                        raise UnknownAssetError(self._unknown_asset_message(db, asset_id))
                    n = latest["latest"] + 1
                    parent = latest["latest"] if parent is None else parent
                target = self.version_dir(asset_id, n)
                if target.exists():
                    # No row owns it (we hold the write lock): a writer died
                    # between rename and commit. Reclaim the number.
                    shutil.rmtree(target)
                target.parent.mkdir(parents=True, exist_ok=True)
                os.replace(stage, target)
                db.execute(
                    "INSERT INTO versions(asset_id, n, parent, created, status, error_type, error_message,"
                    " checks_passed, check_summary, seconds, parts, triangles, source_sha)"
                    " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    (
                        asset_id,
                        n,
                        parent,
                        now,
                        status,
                        row["error_type"],
                        row["error_message"],
                        None if row["checks_passed"] is None else int(bool(row["checks_passed"])),
                        row["check_summary"],
                        float(row["seconds"]),
                        int(row["parts"]),
                        int(row["triangles"]),
                        _sha(source),
                    ),
                )
                db.execute(
                    "UPDATE assets SET latest=?, updated=?, name=COALESCE(?, name) WHERE id=?",
                    (n, now, name, asset_id),
                )
                db.execute("COMMIT")
            except BaseException:
                db.execute("ROLLBACK")
                raise
        record = self.get_version(asset_id, n)
        self._announce(record, new_asset=n == 1)
        return record

    def _new_id(self, db: sqlite3.Connection, name: str) -> str:
        base = _slug(name)
        for _ in range(20):
            candidate = f"{base}-{secrets.token_hex(3)}"
            if db.execute("SELECT 1 FROM assets WHERE id=?", (candidate,)).fetchone() is None:
                return candidate
        raise StoreError(f"could not allocate a fresh id for {name!r}")

    def write_artifact(self, asset_id: str, version: int, rel: str, data: bytes | str) -> Path:
        """Atomically write a derived file (views, exports) into a stored version."""
        self.get_version(asset_id, version)
        return atomic_write(self.version_dir(asset_id, version) / _safe_rel(rel), data)

    # -- asset-level files (not part of any version) ------------------------
    def write_files(self, asset_id: str, files: Mapping[str, bytes | str], *, replacing: str | None = None) -> None:
        """Write files beside the asset's versions, each atomically and all under the
        asset's lock; first remove the old files matching the glob ``replacing``."""
        with self._asset_lock(asset_id) as folder:
            if replacing is not None:
                for old in folder.glob(_asset_rel(replacing)):
                    if old.is_file() and old.name != _ASSET_LOCK:
                        old.unlink()
            for rel, data in files.items():
                atomic_write(folder / _asset_rel(rel), data)

    def write_file(self, asset_id: str, rel: str, data: bytes | str) -> Path:
        """One asset-level file, written atomically under the asset's lock."""
        self.write_files(asset_id, {rel: data})
        return self.asset_dir(asset_id) / _asset_rel(rel)

    def update_file(self, asset_id: str, rel: str, change: Callable[[bytes | None], bytes | str]) -> Path:
        """Read-modify-write of an asset-level file: ``change`` gets the current bytes
        (None when there is no file) and returns the new content, all under the asset's
        lock, so two writers (threads or processes) never lose each other's change."""
        path = self.asset_dir(asset_id) / _asset_rel(rel)
        with self._asset_lock(asset_id):
            try:
                current = path.read_bytes()
            except FileNotFoundError:
                current = None
            atomic_write(path, change(current))
        return path

    @contextmanager
    def _asset_lock(self, asset_id: str) -> Iterator[Path]:
        """Hold the asset's lock: an flock on its lock file, taken through a fresh open file
        each time, so it excludes other threads of this process as well as other processes."""
        self.get_asset(asset_id)  # an unknown asset is the caller's error, not a new folder
        folder = self.asset_dir(asset_id)
        with open(folder / _ASSET_LOCK, "a") as handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            try:
                yield folder
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)

    def artifact_path(self, asset_id: str, version: int, rel: str) -> Path:
        return self.version_dir(asset_id, version) / _safe_rel(rel)

    # -- reading ---------------------------------------------------------
    def get_asset(self, asset_id: str) -> AssetRecord:
        _check_id(asset_id)
        with self._connect() as db:
            row = db.execute(
                "SELECT a.*, v.status AS latest_status,"
                " (SELECT COUNT(*) FROM versions WHERE asset_id=a.id) AS nver"
                " FROM assets a LEFT JOIN versions v ON v.asset_id=a.id AND v.n=a.latest WHERE a.id=?",
                (asset_id,),
            ).fetchone()
            if row is None:
                raise UnknownAssetError(self._unknown_asset_message(db, asset_id))
            return _asset(row)

    def get_version(self, asset_id: str, version: int | None = None) -> VersionRecord:
        """One version (``None``: the latest)."""
        asset = self.get_asset(asset_id)
        n = asset.latest if version is None else int(version)
        with self._connect() as db:
            row = db.execute("SELECT * FROM versions WHERE asset_id=? AND n=?", (asset_id, n)).fetchone()
        if row is None:
            raise UnknownVersionError(
                f"asset {asset_id!r} has no version {n}; its versions are 1..{asset.latest} "
                f"(omit version for the latest)"
            )
        return _version(row)

    def versions(self, asset_id: str) -> list[VersionRecord]:
        self.get_asset(asset_id)
        with self._connect() as db:
            rows = db.execute("SELECT * FROM versions WHERE asset_id=? ORDER BY n", (asset_id,)).fetchall()
        return [_version(r) for r in rows]

    def list_assets(
        self, *, limit: int = 100, offset: int = 0, query: str | None = None
    ) -> tuple[list[AssetRecord], int]:
        """Assets, most recently updated first, and the total count; ``query``
        keeps those whose id or name contains it (case-insensitive)."""
        where, args = "", []
        if query:
            literal = query.lower().replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")
            where = " WHERE lower(a.id) LIKE ? ESCAPE '\\' OR lower(a.name) LIKE ? ESCAPE '\\'"
            args = [f"%{literal}%"] * 2
        with self._connect() as db:
            total = db.execute(f"SELECT COUNT(*) FROM assets a{where}", args).fetchone()[0]
            rows = db.execute(
                "SELECT a.*, v.status AS latest_status,"
                " (SELECT COUNT(*) FROM versions WHERE asset_id=a.id) AS nver"
                f" FROM assets a LEFT JOIN versions v ON v.asset_id=a.id AND v.n=a.latest{where}"
                " ORDER BY a.updated DESC, a.id LIMIT ? OFFSET ?",
                (*args, int(limit), int(offset)),
            ).fetchall()
        return [_asset(r) for r in rows], int(total)

    def read_program(self, asset_id: str, version: int | None = None) -> str:
        rec = self.get_version(asset_id, version)
        return (self.version_dir(asset_id, rec.version) / "program.py").read_text("utf-8")

    def read_json(self, asset_id: str, version: int, rel: str) -> Any:
        path = self.artifact_path(asset_id, version, rel)
        if not path.exists():
            return None
        return json.loads(path.read_text("utf-8"))

    def iter_versions(self) -> Iterator[VersionRecord]:
        with self._connect() as db:
            rows = db.execute("SELECT * FROM versions ORDER BY asset_id, n").fetchall()
        for r in rows:
            yield _version(r)

    def _unknown_asset_message(self, db: sqlite3.Connection, asset_id: str) -> str:
        ids = [r[0] for r in db.execute("SELECT id FROM assets ORDER BY updated DESC LIMIT 500")]
        close = difflib.get_close_matches(asset_id, ids, n=3, cutoff=0.5)
        hint = f" Did you mean {', '.join(map(repr, close))}?" if close else ""
        return (
            f"unknown asset_id {asset_id!r}.{hint} Call list_assets to see stored assets, "
            "or run_program without asset_id to create a new one."
        )


class _Borrowed:
    """``with`` support for a kept connection: never leaves a transaction open."""

    def __init__(self, db: sqlite3.Connection):
        self.db = db

    def __enter__(self) -> sqlite3.Connection:
        return self.db

    def __exit__(self, *exc) -> None:
        if self.db.in_transaction:  # only after an error inside BEGIN ... COMMIT
            self.db.execute("ROLLBACK")


def _check_id(asset_id: str) -> None:
    if not isinstance(asset_id, str) or not _ASSET_ID_RE.match(asset_id):
        raise UnknownAssetError(
            f"asset_id {asset_id!r} is not a valid id (lowercase letters, digits, '-' and '_', "
            "like 'table-3fa2c1'). Call list_assets to see stored assets."
        )


def _safe_rel(rel: str) -> str:
    parts = Path(rel).parts
    if not parts or Path(rel).is_absolute() or any(p in ("..", "") for p in parts):
        raise ValueError(f"artifact path {rel!r} must be relative and stay inside the version")
    return str(Path(*parts))


def _asset_rel(rel: str) -> str:
    """An asset-level file's path: inside the asset, beside (never inside) its versions."""
    rel = _safe_rel(rel)
    if _VERSION_DIR.match(Path(rel).parts[0]) or rel == _ASSET_LOCK:
        raise ValueError(f"asset file {rel!r} would overwrite a version or the asset's lock")
    return rel


def _asset(row: sqlite3.Row) -> AssetRecord:
    return AssetRecord(
        asset_id=row["id"],
        name=row["name"],
        created=row["created"],
        updated=row["updated"],
        latest=row["latest"],
        latest_status=row["latest_status"] or "ok",
        versions=row["nver"],
    )


def _version(row: sqlite3.Row) -> VersionRecord:
    cp = row["checks_passed"]
    return VersionRecord(
        asset_id=row["asset_id"],
        version=row["n"],
        parent=row["parent"],
        created=row["created"],
        status=row["status"],
        error_type=row["error_type"],
        error_message=row["error_message"],
        checks_passed=None if cp is None else bool(cp),
        check_summary=row["check_summary"],
        seconds=row["seconds"],
        parts=row["parts"],
        triangles=row["triangles"],
        source_sha=row["source_sha"],
    )
