"""Model calls across a whole batch: a global gate, retries, and token accounting.

The :class:`Gate` lives in one place (a manager process for the local
engine, an actor for Ray) and every worker asks it before each call, so
``--concurrency`` and ``--rpm`` hold for the batch, not per worker.
:class:`LimitedBackend` wraps the configured model backend with that gate,
retries rate limits and server errors with exponential backoff, and counts
the tokens the provider reported.
"""

from __future__ import annotations

import collections
import random
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import anyio

from adsl_mcp.agents.backends import Backend, BackendError, Completion, Message

__all__ = ["Gate", "LimitedBackend", "Usage", "is_retryable"]

RETRY_STATUS = {408, 409, 429, 500, 502, 503, 504, 529}
RETRY_ERRORS = {
    "APIConnectionError",
    "APITimeoutError",
    "RateLimitError",
    "InternalServerError",
    "OverloadedError",
    "ServiceUnavailableError",
}


class Gate:
    """At most ``concurrency`` calls at once and ``rpm`` call starts per minute (0: no limit).

    Non-blocking on purpose: :meth:`try_acquire` answers at once with 0.0 (a
    slot is yours; call :meth:`release` when done) or the seconds to wait
    before asking again, so it works the same behind a manager proxy or a
    Ray actor without tying up either.
    """

    def __init__(self, concurrency: int, rpm: int = 0, window: float = 60.0):
        self.concurrency = max(1, int(concurrency))
        self.rpm = max(0, int(rpm))
        self.window = window  # seconds the rpm counts over (a minute; tests shorten it)
        self._active = 0
        self._peak = 0
        self._starts: collections.deque[float] = collections.deque()
        self._lock = threading.Lock()

    def try_acquire(self) -> float:
        with self._lock:
            now = time.monotonic()
            while self._starts and now - self._starts[0] >= self.window:
                self._starts.popleft()
            if self._active >= self.concurrency:
                return 0.05
            if self.rpm and len(self._starts) >= self.rpm:
                return max(0.01, self.window - (now - self._starts[0]))
            self._active += 1
            self._peak = max(self._peak, self._active)
            self._starts.append(now)
            return 0.0

    def release(self) -> None:
        with self._lock:
            self._active = max(0, self._active - 1)

    def peak(self) -> int:
        """The most calls that were ever in flight at once."""
        return self._peak


def is_retryable(exc: BaseException) -> bool:
    """A rate limit, an overloaded or failing server, or a dropped connection: worth another try."""
    cause = exc.__cause__ or exc
    status = getattr(cause, "status_code", None) or getattr(getattr(cause, "response", None), "status_code", None)
    return (isinstance(status, int) and status in RETRY_STATUS) or type(cause).__name__ in RETRY_ERRORS


@dataclass
class Usage:
    """What one item's model calls cost, as the provider reported it."""

    calls: int = 0
    input_tokens: int = 0
    output_tokens: int = 0
    retries: int = 0
    unreported: int = 0  # calls whose provider gave no usage figures

    def cost(self, price_in: float | None, price_out: float | None) -> float | None:
        """US dollars at the given prices per million tokens; None without prices."""
        if price_in is None and price_out is None:
            return None
        return round(self.input_tokens * (price_in or 0) / 1e6 + self.output_tokens * (price_out or 0) / 1e6, 6)


class LimitedBackend:
    """``backend`` behind the batch's gate, with retries and usage counting."""

    def __init__(
        self, backend: Backend, gate: Any, *, retries: int = 4, backoff: float = 1.0, max_backoff: float = 60.0
    ):
        self.inner = backend
        self.name = backend.name
        self.gate = gate
        self.retries = retries
        self.backoff = backoff
        self.max_backoff = max_backoff
        self.usage = Usage()

    async def _acquire(self) -> None:
        while True:
            wait = await anyio.to_thread.run_sync(self.gate.try_acquire)
            if wait <= 0:
                return
            await anyio.sleep(min(wait, 1.0))

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        for attempt in range(self.retries + 1):
            await self._acquire()
            try:
                completion = await self.inner.complete(system, messages, max_tokens)
            except BackendError as exc:
                if attempt == self.retries or not is_retryable(exc):
                    raise
            else:
                self._count(completion)
                return completion
            finally:
                await anyio.to_thread.run_sync(self.gate.release)
            self.usage.retries += 1
            await anyio.sleep(min(self.max_backoff, self.backoff * 2**attempt) * random.uniform(0.8, 1.2))
        raise AssertionError("unreachable: the last attempt returns or raises")

    def _count(self, completion: Completion) -> None:
        u = self.usage
        u.calls += 1
        if completion.input_tokens is None and completion.output_tokens is None:
            u.unreported += 1
        u.input_tokens += completion.input_tokens or 0
        u.output_tokens += completion.output_tokens or 0
