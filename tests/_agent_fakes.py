"""Scripted model endpoints for the agent tests.

Two loopback HTTP servers speak the real wire formats (OpenAI chat
completions, Anthropic Messages) so the real ``openai`` / ``anthropic`` SDKs
talk to them; a sampling callback does the same for MCP. All three answer
from one :class:`Script`: per-role queues of answers, the role read from the
first line of the system prompt (``role: coder``).
"""

from __future__ import annotations

import base64
import json
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

Answer = str | Callable[[dict[str, Any]], str]


@dataclass
class Call:
    role: str
    system: str
    texts: list[str]  # every text part, in order
    images: int  # image parts received
    cached: int = 0  # characters of the system prompt marked for the prompt cache
    pictures: list[bytes] = field(default_factory=list)  # the decoded image bytes, in order

    @property
    def seen(self) -> str:
        """Everything the model read: the system prompt and every text part."""
        return "\n".join([self.system, *self.texts])


@dataclass
class Script:
    """Answers by role; each call pops the next one (the last one repeats)."""

    answers: dict[str, list[Answer]]
    calls: list[Call] = field(default_factory=list)
    _queues: dict[str, deque] = field(default_factory=dict)
    delay: float = 0.0  # seconds each HTTP answer takes (to see calls overlap)
    fail_first: int = 0  # the first N HTTP requests are refused with fail_status ...
    fail_status: int = 429  # ... as a rate-limited or overloaded server does
    spans: list[tuple[float, float]] = field(default_factory=list)  # (start, end) of each answered request
    requests: int = 0  # HTTP requests received, refused ones included

    def __post_init__(self) -> None:
        self._queues = {role: deque(items) for role, items in self.answers.items()}
        self._lock = threading.Lock()

    def answer(self, system: str, texts: list[str], images: list[bytes], cached: int = 0) -> str:
        first = system.splitlines()[0] if system else ""
        assert first.startswith("role: "), f"system prompt must start with 'role: ', got {first!r}"
        role = first.removeprefix("role: ").strip()
        with self._lock:
            call = Call(role, system, texts, len(images), cached, list(images))
            self.calls.append(call)
            queue = self._queues.get(role)
            assert queue, f"the script has no answer for role {role!r}"
            item = queue[0] if len(queue) == 1 else queue.popleft()
        return item(call.__dict__) if callable(item) else item

    def roles(self) -> list[str]:
        return [c.role for c in self.calls]

    def by_role(self, role: str) -> list[Call]:
        return [c for c in self.calls if c.role == role]


def _openai_texts(messages: list[dict]) -> tuple[str, list[str], list[bytes]]:
    system, texts, images = "", [], []
    for m in messages:
        content = m["content"]
        parts = [{"type": "text", "text": content}] if isinstance(content, str) else content
        for p in parts:
            if p["type"] == "text":
                if m["role"] == "system":
                    system = p["text"]
                else:
                    texts.append(p["text"])
            elif p["type"] == "image_url":
                url = p["image_url"]["url"]
                assert url.startswith("data:image/"), "images go as base64 data URLs"
                images.append(base64.b64decode(url.partition(",")[2]))
    return system, texts, images


def _anthropic_texts(body: dict) -> tuple[str, list[str], list[bytes], int]:
    texts, images = [], []
    for m in body["messages"]:
        for p in m["content"]:
            if p["type"] == "text":
                texts.append(p["text"])
            elif p["type"] == "image":
                assert p["source"]["type"] == "base64"
                images.append(base64.b64decode(p["source"]["data"]))
    system, cached = body.get("system") or "", 0
    if not isinstance(system, str):  # blocks; the stable head marked for the prompt cache
        cached = sum(len(b["text"]) for b in system if b.get("cache_control") == {"type": "ephemeral"})
        system = "".join(block["text"] for block in system)
    return system, texts, images, cached


class _Handler(BaseHTTPRequestHandler):
    script: Script
    flavour: str
    strict_limits: bool = False

    def log_message(self, *args: Any) -> None:  # keep test output clean
        pass

    def do_POST(self) -> None:
        body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
        start = time.monotonic()
        with self.script._lock:
            number = self.script.requests
            self.script.requests += 1
        if number < self.script.fail_first:
            return self._send(
                self.script.fail_status,
                {
                    "error": {
                        "message": "Rate limit reached; try again later.",
                        "type": "rate_limit_error",
                        "code": None,
                    }
                },
            )
        if self.flavour == "openai":
            assert self.path.endswith("/chat/completions"), self.path
            if self.strict_limits and "max_tokens" in body:  # as OpenAI's reasoning models answer
                return self._send(
                    400,
                    {
                        "error": {
                            "message": "Unsupported parameter: 'max_tokens' is not supported with this model. "
                            "Use 'max_completion_tokens' instead.",
                            "type": "invalid_request_error",
                            "param": "max_tokens",
                            "code": "unsupported_parameter",
                        }
                    },
                )
            system, texts, images = _openai_texts(body["messages"])
            text = self.script.answer(system, texts, images)
            reply = {
                "id": "chatcmpl-1",
                "object": "chat.completion",
                "created": 0,
                "model": body["model"],
                "choices": [{"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": text}}],
                "usage": {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18},
            }
        else:
            assert self.path.endswith("/v1/messages"), self.path
            system, texts, images, cached = _anthropic_texts(body)
            text = self.script.answer(system, texts, images, cached)
            reply = {
                "id": "msg_1",
                "type": "message",
                "role": "assistant",
                "model": body["model"],
                "content": [{"type": "text", "text": text}],
                "stop_reason": "end_turn",
                "stop_sequence": None,
                "usage": {"input_tokens": 13, "output_tokens": 5},
            }
        time.sleep(self.script.delay)
        with self.script._lock:
            self.script.spans.append((start, time.monotonic()))
        self._send(200, reply)

    def _send(self, status: int, reply: dict) -> None:
        data = json.dumps(reply).encode()
        try:
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client gave up (a cancelled call): nothing to answer


class FakeEndpoint:
    """A scripted OpenAI- or Anthropic-compatible server on 127.0.0.1 (context manager)."""

    def __init__(self, script: Script, flavour: str, *, strict_limits: bool = False):
        assert flavour in ("openai", "anthropic")
        handler = type("Handler", (_Handler,), {"script": script, "flavour": flavour, "strict_limits": strict_limits})
        self.server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.flavour = flavour
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    @property
    def base_url(self) -> str:
        host, port = self.server.server_address[:2]
        return f"http://{host}:{port}" + ("/v1" if self.flavour == "openai" else "")

    def env(self) -> dict[str, str]:
        return {
            "ADSL_LLM_PROVIDER": self.flavour,
            "ADSL_LLM_BASE_URL": self.base_url,
            "ADSL_LLM_API_KEY": "test-key",
            "ADSL_LLM_MODEL": "scripted",
        }

    def __enter__(self) -> FakeEndpoint:
        self.thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.server.shutdown()
        self.server.server_close()
        self.thread.join(5)


def sampling_callback(script: Script):
    """An MCP client ``sampling_callback`` answering from ``script``."""
    from mcp.types import CreateMessageResult, TextContent

    async def callback(ctx: Any, params: Any) -> CreateMessageResult:
        texts = [m.content.text for m in params.messages if m.content.type == "text"]
        images = [base64.b64decode(m.content.data) for m in params.messages if m.content.type == "image"]
        text = script.answer(params.system_prompt or "", texts, images)
        return CreateMessageResult(
            role="assistant", model="scripted", stop_reason="endTurn", content=TextContent(type="text", text=text)
        )

    return callback
