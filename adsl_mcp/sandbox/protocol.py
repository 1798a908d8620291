"""Bytes on the wire: the child's result frame and the zygote control messages.

Only JSON and raw scene bytes cross a process boundary, never pickle. The
parent treats every byte a child sends as hostile: sizes are checked before
anything is decoded, and the scene's zip is measured before it is unpacked.
"""

from __future__ import annotations

import io
import json
import os
import struct
import zipfile

from adsl.scene import Scene
from adsl.scene_decode import SceneRejected, loads_bounded

MAGIC = b"ADSLRUN1"
_HEAD = struct.Struct("<8sII")  # magic, json length, scene length
MAX_HEADER = 256 * 1024
MAX_HEADER_DEPTH = 8  # {"error": {...}, "layers": [...]}: two levels are used


def encode_result(header: dict, scene_bytes: bytes = b"") -> bytes:
    """One frame: magic, two lengths, the JSON header, the scene bytes."""
    body = json.dumps(header, default=str).encode()
    if len(body) > MAX_HEADER:  # a huge message/traceback: keep the frame parseable
        header = dict(header)
        error = dict(header.get("error") or {})
        for key in ("message", "traceback", "hint"):
            if isinstance(error.get(key), str):
                error[key] = error[key][:4000]
        header["error"] = error or None
        body = json.dumps(header, default=str).encode()[:MAX_HEADER]
    return _HEAD.pack(MAGIC, len(body), len(scene_bytes)) + body + scene_bytes


class BadResult(ValueError):
    """The child's result frame is malformed or too large."""


def decode_result(frame: bytes, max_scene: int) -> tuple[dict, bytes]:
    """Split a frame into (header dict, scene bytes); raises :class:`BadResult`."""
    if len(frame) < _HEAD.size:
        raise BadResult("truncated result frame")
    magic, n_json, n_scene = _HEAD.unpack_from(frame)
    if magic != MAGIC:
        raise BadResult("result frame has no marker")
    if n_json > MAX_HEADER or n_scene > max_scene:
        raise BadResult(f"result too large ({n_json} + {n_scene} bytes)")
    if len(frame) != _HEAD.size + n_json + n_scene:
        raise BadResult("result frame length does not match its header")
    try:
        header = loads_bounded(
            frame[_HEAD.size : _HEAD.size + n_json], max_depth=MAX_HEADER_DEPTH, what="the result header"
        )
    except SceneRejected as exc:
        raise BadResult(str(exc)) from None
    if not isinstance(header, dict):
        raise BadResult("result header is not an object")
    return header, frame[_HEAD.size + n_json :]


class InvalidScene(BadResult):
    """The scene decodes but breaks a bound the program chose to break (an
    out-of-range face index, an over-long label): the program's error."""


def decode_scene(data: bytes, *, max_unpacked: int, max_parts: int, max_triangles: int) -> Scene:
    """``Scene.from_bytes`` with the zip measured first (no zip bombs) and the
    counts checked against the limits before any array is read."""
    try:
        infos = zipfile.ZipFile(io.BytesIO(data)).infolist()
    except zipfile.BadZipFile as exc:
        raise BadResult(f"scene bytes are not a scene file: {exc}") from None
    unpacked = sum(i.file_size for i in infos)
    if unpacked > max_unpacked:
        raise BadResult(f"scene unpacks to {unpacked} bytes, more than the {max_unpacked} allowed")
    try:
        return Scene.from_bytes(data, max_parts=max_parts, max_triangles=max_triangles)
    except SceneRejected as exc:
        raise InvalidScene(str(exc)) from None
    except (ValueError, KeyError, TypeError, zipfile.BadZipFile, RecursionError, MemoryError) as exc:
        raise BadResult(f"scene bytes do not decode: {type(exc).__name__}: {exc}") from None


# -- zygote control channel (SOCK_SEQPACKET: one datagram per message) -------

CONTROL_MAX = 64 * 1024


def pack(message: dict) -> bytes:
    return json.dumps(message).encode()


def unpack(data: bytes) -> dict:
    message = loads_bounded(data, max_depth=MAX_HEADER_DEPTH, what="a control message")
    if not isinstance(message, dict):
        raise ValueError("control message is not an object")
    return message


def write_all(fd: int, data: bytes) -> None:
    """Write every byte of ``data`` to ``fd`` (a pipe takes a bounded amount per call)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]
