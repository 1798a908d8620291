"""Model backends: where the roles' prompts are sent.

Three backends, chosen by ``ADSL_LLM_PROVIDER``:

``openai``     any OpenAI-compatible chat-completions endpoint (``openai`` SDK)
``anthropic``  the Anthropic Messages API (``anthropic`` SDK)
``sampling``   MCP sampling: the host's own model, through the client

``ADSL_LLM_BASE_URL``, ``ADSL_LLM_API_KEY``, ``ADSL_LLM_MODEL`` and
``ADSL_LLM_TIMEOUT`` (seconds per request) configure the first two; the SDK's
own key variable (``OPENAI_API_KEY``, ``ANTHROPIC_API_KEY``, ...) stands in
for ``ADSL_LLM_API_KEY``. With no provider set, sampling is used when the
client offers it. Every backend takes the same neutral messages (text and
PNG/JPEG parts) and returns a :class:`Completion`. A configuration that
cannot work is a :class:`NotConfigured` before any request; a request that
fails, for whatever reason the SDK gives, is a :class:`BackendError`.
"""

from __future__ import annotations

import base64
import math
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

__all__ = [
    "ImagePart",
    "Message",
    "Completion",
    "Backend",
    "BackendError",
    "NotConfigured",
    "OpenAIBackend",
    "AnthropicBackend",
    "SamplingBackend",
    "backend_from_env",
    "ENV_VARS",
]

# Anthropic caches prompt prefixes from 1024 tokens (2048 on Haiku); a shorter marked prefix is
# simply not cached, so mark anything that may reach the smaller minimum.
CACHE_MIN_CHARS = 4 * 1024
ENV_VARS = ("ADSL_LLM_PROVIDER", "ADSL_LLM_BASE_URL", "ADSL_LLM_API_KEY", "ADSL_LLM_MODEL", "ADSL_LLM_TIMEOUT")
DEFAULT_TIMEOUT = 300.0
PROVIDERS = ("openai", "anthropic", "sampling")


@dataclass(frozen=True)
class ImagePart:
    """An image for the model: encoded PNG or JPEG bytes."""

    data: bytes
    mime_type: str = "image/png"
    width: int = 0
    height: int = 0

    @property
    def b64(self) -> str:
        return base64.b64encode(self.data).decode("ascii")

    def estimated_tokens(self) -> int:
        """Image input cost as vision APIs bill it, roughly ``w*h/750`` tokens."""
        if self.width and self.height:
            return max(1, self.width * self.height // 750)
        return 1000


@dataclass
class Message:
    """One chat turn: ``role`` is ``user`` or ``assistant``; parts are text or images."""

    role: str
    parts: list[str | ImagePart] = field(default_factory=list)

    @property
    def text(self) -> str:
        return "\n\n".join(p for p in self.parts if isinstance(p, str))

    @property
    def images(self) -> list[ImagePart]:
        return [p for p in self.parts if isinstance(p, ImagePart)]


@dataclass
class Completion:
    text: str
    model: str = ""
    input_tokens: int | None = None  # as reported by the provider
    output_tokens: int | None = None
    seconds: float = 0.0


class Backend(Protocol):
    name: str

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion: ...


class BackendError(RuntimeError):
    """The model endpoint failed (after the SDK's own retries)."""


class NotConfigured(RuntimeError):
    """No model backend is available; the message names the variables to set."""


def _not_configured(reason: str) -> NotConfigured:
    return NotConfigured(
        f"{reason}. The agent tools need a model: set ADSL_LLM_PROVIDER=openai (any "
        "OpenAI-compatible endpoint; also ADSL_LLM_MODEL, ADSL_LLM_API_KEY and, for a "
        "non-OpenAI server, ADSL_LLM_BASE_URL) or ADSL_LLM_PROVIDER=anthropic (ADSL_LLM_MODEL, "
        "ADSL_LLM_API_KEY), or connect with a client that supports MCP sampling. Without a "
        "model, drive the loop yourself: get the planner/coder/critic prompts and use "
        "run_program, check_constraints and render_views."
    )


def _no_key(provider: str, sdk_variable: str, detail: str = "") -> NotConfigured:
    return NotConfigured(
        f"ADSL_LLM_PROVIDER={provider}, but no API key is set (ADSL_LLM_API_KEY is empty and so is "
        f"{sdk_variable}){detail}. Set ADSL_LLM_API_KEY to the endpoint's key; a local server that "
        "ignores keys accepts any value."
    )


def _failure(provider: str, exc: Exception) -> BackendError:
    # The SDKs raise their own errors for HTTP trouble, but TypeError/ValueError for a client
    # they cannot use (no credentials resolved at request time); all mean the endpoint failed.
    return BackendError(f"{provider} endpoint failed: {type(exc).__name__}: {exc}")


class OpenAIBackend:
    """Chat completions through the ``openai`` SDK (OpenAI, vLLM, Ollama, OpenRouter, ...)."""

    name = "openai"

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key: str | None = None,
        timeout: float = DEFAULT_TIMEOUT,
        max_retries: int = 2,
    ):
        import openai

        self.model = model
        # Local servers ignore the key, but the SDK insists on one.
        key = api_key or os.environ.get("OPENAI_API_KEY") or ("unused" if base_url else None)
        try:
            self._client = openai.AsyncOpenAI(base_url=base_url, api_key=key, timeout=timeout, max_retries=max_retries)
        except openai.OpenAIError:
            if key is None:  # nor any other credential the SDK looks for
                raise _no_key("openai", "OPENAI_API_KEY", " and ADSL_LLM_BASE_URL is not set") from None
            raise
        self._bad_request = openai.BadRequestError
        self._limit_param = "max_tokens"

    @staticmethod
    def _content(message: Message) -> Any:
        if not message.images:
            return message.text
        parts: list[dict[str, Any]] = []
        for p in message.parts:
            if isinstance(p, str):
                parts.append({"type": "text", "text": p})
            else:
                parts.append({"type": "image_url", "image_url": {"url": f"data:{p.mime_type};base64,{p.b64}"}})
        return parts

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        payload = [{"role": "system", "content": system}]
        payload += [{"role": m.role, "content": self._content(m)} for m in messages]
        start = time.perf_counter()
        try:
            try:
                reply = await self._client.chat.completions.create(
                    model=self.model, messages=payload, **{self._limit_param: max_tokens}
                )
            except self._bad_request as exc:
                # OpenAI's reasoning models refuse `max_tokens`; other servers only know it.
                if self._limit_param != "max_tokens" or "max_completion_tokens" not in str(exc):
                    raise
                self._limit_param = "max_completion_tokens"
                reply = await self._client.chat.completions.create(
                    model=self.model, messages=payload, max_completion_tokens=max_tokens
                )
        except Exception as exc:
            raise _failure("openai", exc) from exc
        if not reply.choices:
            raise BackendError("openai endpoint returned no choices")
        usage = reply.usage
        return Completion(
            text=reply.choices[0].message.content or "",
            model=reply.model or self.model,
            input_tokens=getattr(usage, "prompt_tokens", None),
            output_tokens=getattr(usage, "completion_tokens", None),
            seconds=time.perf_counter() - start,
        )


class AnthropicBackend:
    """The Messages API through the ``anthropic`` SDK."""

    name = "anthropic"

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key: str | None = None,
        timeout: float = DEFAULT_TIMEOUT,
        max_retries: int = 2,
    ):
        import anthropic

        self.model = model
        try:
            client = anthropic.AsyncAnthropic(
                base_url=base_url, api_key=api_key, timeout=timeout, max_retries=max_retries
            )
        except anthropic.AnthropicError as exc:  # e.g. a credential profile it was pointed at is missing
            if api_key is None:
                raise _no_key(
                    "anthropic", "ANTHROPIC_API_KEY", f" and the SDK found no other credential ({exc})"
                ) from None
            raise
        # The SDK finds keys, tokens and credential profiles itself, but only says it found none at
        # the first request; ask it now. (`_token_cache` holds profile or federation credentials.)
        if not (client.api_key or client.auth_token or getattr(client, "_token_cache", None) is not None):
            raise _no_key("anthropic", "ANTHROPIC_API_KEY")
        self._client = client

    @staticmethod
    def _system(system: str) -> str | list[dict[str, Any]]:
        """A prompt whose head is stable across calls (``system.stable`` characters) is sent as two
        blocks, the head marked for Anthropic's prompt cache (billed at a tenth when reused)."""
        stable = getattr(system, "stable", 0)
        if stable < CACHE_MIN_CHARS:
            return str(system)
        return [
            {"type": "text", "text": system[:stable], "cache_control": {"type": "ephemeral"}},
            {"type": "text", "text": system[stable:]},
        ]

    @staticmethod
    def _content(message: Message) -> list[dict[str, Any]]:
        parts: list[dict[str, Any]] = []
        for p in message.parts:
            if isinstance(p, str):
                parts.append({"type": "text", "text": p})
            else:
                parts.append({"type": "image", "source": {"type": "base64", "media_type": p.mime_type, "data": p.b64}})
        return parts

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        start = time.perf_counter()
        try:
            reply = await self._client.messages.create(
                model=self.model,
                system=self._system(system),
                max_tokens=max_tokens,
                messages=[{"role": m.role, "content": self._content(m)} for m in messages],
            )
        except Exception as exc:
            raise _failure("anthropic", exc) from exc
        text = "".join(block.text for block in reply.content if getattr(block, "type", "") == "text")
        return Completion(
            text=text,
            model=reply.model or self.model,
            input_tokens=reply.usage.input_tokens if reply.usage else None,
            output_tokens=reply.usage.output_tokens if reply.usage else None,
            seconds=time.perf_counter() - start,
        )


class SamplingBackend:
    """MCP sampling: ``sampling/createMessage`` to the connected client, mid-call.

    Needs a client that declared the ``sampling`` capability on a connection
    with a back-channel (the initialize-handshake protocol versions). A
    2026-07-28 connection can only sample before a tool body runs, which a
    loop of many model calls cannot use.
    """

    name = "sampling"

    def __init__(self, ctx: Any):
        self._ctx = ctx

    @staticmethod
    def available(ctx: Any) -> str | None:
        """None when sampling works on this request, else the reason it does not."""
        if ctx is None:
            return "no MCP client request to sample through"
        caps = ctx.client_capabilities
        if caps is None or caps.sampling is None:
            return "the MCP client does not declare the sampling capability"
        from mcp_types.version import is_version_at_least

        version = ctx.protocol_version
        if version is not None and is_version_at_least(version, "2026-07-28"):
            return (
                f"MCP sampling inside a long-running tool needs a back-channel, which protocol "
                f"{version} does not have (connect with the initialize handshake, protocol 2025-11-25)"
            )
        return None

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        import warnings

        from mcp import MCPDeprecationWarning, MCPError
        from mcp.types import ImageContent, SamplingMessage, TextContent

        # One content block per sampling message: lists need 2025-11-25 peers.
        sampled: list[SamplingMessage] = []
        for m in messages:
            for p in m.parts:
                content = (
                    TextContent(type="text", text=p)
                    if isinstance(p, str)
                    else ImageContent(type="image", data=p.b64, mime_type=p.mime_type)
                )
                sampled.append(SamplingMessage(role=m.role, content=content))
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", MCPDeprecationWarning)
                reply = await self._ctx.session.create_message(
                    sampled, max_tokens=max_tokens, system_prompt=system, related_request_id=self._ctx.request_id
                )
        except MCPError as exc:
            raise BackendError(f"MCP sampling failed: {exc}") from exc
        except Exception as exc:  # e.g. a reply that is not a CreateMessageResult
            raise BackendError(f"MCP sampling failed: {type(exc).__name__}: {exc}") from exc
        content = reply.content
        text = content.text if getattr(content, "type", "") == "text" else ""
        return Completion(text=text, model=reply.model or "", seconds=time.perf_counter() - start)


def backend_from_env(ctx: Any = None, env: Mapping[str, str] | None = None) -> Backend:
    """The backend the environment asks for.

    Raises:
        NotConfigured: nothing usable is configured; the message says what to set.
    """
    env = os.environ if env is None else env
    provider = env.get("ADSL_LLM_PROVIDER", "").strip().lower()
    model = env.get("ADSL_LLM_MODEL", "").strip()
    base_url = env.get("ADSL_LLM_BASE_URL", "").strip() or None
    api_key = env.get("ADSL_LLM_API_KEY", "").strip() or None
    if provider in ("", "sampling"):
        reason = SamplingBackend.available(ctx)
        if reason is None:
            return SamplingBackend(ctx)
        if provider == "sampling":
            raise _not_configured(f"ADSL_LLM_PROVIDER=sampling, but {reason}")
        raise _not_configured(f"ADSL_LLM_PROVIDER is not set and {reason}")
    if provider not in PROVIDERS:
        raise _not_configured(f"ADSL_LLM_PROVIDER={provider!r} is not one of {', '.join(PROVIDERS)}")
    if not model:
        raise _not_configured(f"ADSL_LLM_PROVIDER={provider} needs ADSL_LLM_MODEL (the model name)")
    timeout = _timeout(env.get("ADSL_LLM_TIMEOUT", ""))
    cls = OpenAIBackend if provider == "openai" else AnthropicBackend
    try:
        return cls(model, base_url=base_url, api_key=api_key, timeout=timeout)
    except NotConfigured:
        raise
    except ImportError as exc:
        raise NotConfigured(
            f"ADSL_LLM_PROVIDER={provider} needs the {provider} package ({exc}); install adsl-mcp[llm]"
        ) from None
    except Exception as exc:  # the SDK refuses a setting, most likely the URL
        raise NotConfigured(
            f"ADSL_LLM_PROVIDER={provider}: the {provider} SDK refuses its settings "
            f"(ADSL_LLM_BASE_URL={base_url!r}, ADSL_LLM_MODEL={model!r}): "
            f"{type(exc).__name__}: {exc}"
        ) from None


def _timeout(raw: str) -> float:
    """``ADSL_LLM_TIMEOUT`` as seconds; empty means the default."""
    if not raw.strip():
        return DEFAULT_TIMEOUT
    try:
        seconds = float(raw)
    except ValueError:
        seconds = math.nan
    if not (math.isfinite(seconds) and seconds > 0):
        raise NotConfigured(
            f"ADSL_LLM_TIMEOUT={raw!r} is not a number of seconds: set a positive number "
            f"such as 300, or leave it unset for the default of {DEFAULT_TIMEOUT:g}"
        )
    return seconds
