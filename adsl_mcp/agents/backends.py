"""Model backends: where the roles' prompts are sent.

Three backends, chosen by ``ADSL_LLM_PROVIDER``:

``openai``     any OpenAI-compatible chat-completions endpoint (``openai`` SDK)
``anthropic``  the Anthropic Messages API (``anthropic`` SDK)
``sampling``   MCP sampling: the host's own model, through the client

``ADSL_LLM_BASE_URL``, ``ADSL_LLM_API_KEY`` and ``ADSL_LLM_MODEL`` configure
the first two. With no provider set, sampling is used when the client offers
it. Every backend takes the same neutral messages (text and PNG/JPEG parts)
and returns a :class:`Completion`.
"""

from __future__ import annotations

import base64
import os
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, Sequence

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
ENV_VARS = ("ADSL_LLM_PROVIDER", "ADSL_LLM_BASE_URL", "ADSL_LLM_API_KEY", "ADSL_LLM_MODEL")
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


class OpenAIBackend:
    """Chat completions through the ``openai`` SDK (OpenAI, vLLM, Ollama, OpenRouter, ...)."""

    name = "openai"

    def __init__(self, model: str, *, base_url: str | None = None, api_key: str | None = None,
                 timeout: float = 300.0, max_retries: int = 2):
        import openai

        self.model = model
        # Local servers ignore the key, but the SDK insists on one.
        key = api_key or os.environ.get("OPENAI_API_KEY") or ("unused" if base_url else None)
        self._client = openai.AsyncOpenAI(base_url=base_url, api_key=key, timeout=timeout,
                                          max_retries=max_retries)
        self._errors = (openai.OpenAIError,)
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
                parts.append({"type": "image_url",
                              "image_url": {"url": f"data:{p.mime_type};base64,{p.b64}"}})
        return parts

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        payload = [{"role": "system", "content": system}]
        payload += [{"role": m.role, "content": self._content(m)} for m in messages]
        start = time.perf_counter()
        try:
            try:
                reply = await self._client.chat.completions.create(
                    model=self.model, messages=payload, **{self._limit_param: max_tokens})
            except self._bad_request as exc:
                # OpenAI's reasoning models refuse `max_tokens`; other servers only know it.
                if self._limit_param != "max_tokens" or "max_completion_tokens" not in str(exc):
                    raise
                self._limit_param = "max_completion_tokens"
                reply = await self._client.chat.completions.create(
                    model=self.model, messages=payload, max_completion_tokens=max_tokens)
        except self._errors as exc:
            raise BackendError(f"openai endpoint failed: {exc}") from exc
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

    def __init__(self, model: str, *, base_url: str | None = None, api_key: str | None = None,
                 timeout: float = 300.0, max_retries: int = 2):
        import anthropic

        self.model = model
        self._client = anthropic.AsyncAnthropic(base_url=base_url, api_key=api_key, timeout=timeout,
                                                max_retries=max_retries)
        self._errors = (anthropic.AnthropicError,)

    @staticmethod
    def _system(system: str) -> str | list[dict[str, Any]]:
        """A prompt whose head is stable across calls (``system.stable`` characters) is sent as two
        blocks, the head marked for Anthropic's prompt cache (billed at a tenth when reused)."""
        stable = getattr(system, "stable", 0)
        if stable < CACHE_MIN_CHARS:
            return str(system)
        return [{"type": "text", "text": system[:stable], "cache_control": {"type": "ephemeral"}},
                {"type": "text", "text": system[stable:]}]

    @staticmethod
    def _content(message: Message) -> list[dict[str, Any]]:
        parts: list[dict[str, Any]] = []
        for p in message.parts:
            if isinstance(p, str):
                parts.append({"type": "text", "text": p})
            else:
                parts.append({"type": "image", "source": {"type": "base64", "media_type": p.mime_type,
                                                          "data": p.b64}})
        return parts

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        start = time.perf_counter()
        try:
            reply = await self._client.messages.create(
                model=self.model, system=self._system(system), max_tokens=max_tokens,
                messages=[{"role": m.role, "content": self._content(m)} for m in messages])
        except self._errors as exc:
            raise BackendError(f"anthropic endpoint failed: {exc}") from exc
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
            return (f"MCP sampling inside a long-running tool needs a back-channel, which protocol "
                    f"{version} does not have (connect with the initialize handshake, protocol 2025-11-25)")
        return None

    async def complete(self, system: str, messages: Sequence[Message], max_tokens: int) -> Completion:
        import warnings

        from mcp import MCPDeprecationWarning, MCPError
        from mcp.types import ImageContent, SamplingMessage, TextContent

        # One content block per sampling message: lists need 2025-11-25 peers.
        sampled: list[SamplingMessage] = []
        for m in messages:
            for p in m.parts:
                content = (TextContent(type="text", text=p) if isinstance(p, str)
                           else ImageContent(type="image", data=p.b64, mime_type=p.mime_type))
                sampled.append(SamplingMessage(role=m.role, content=content))
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", MCPDeprecationWarning)
                reply = await self._ctx.session.create_message(
                    sampled, max_tokens=max_tokens, system_prompt=system,
                    related_request_id=self._ctx.request_id)
        except MCPError as exc:
            raise BackendError(f"MCP sampling failed: {exc}") from exc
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
    timeout = float(env.get("ADSL_LLM_TIMEOUT", "300"))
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
    cls = OpenAIBackend if provider == "openai" else AnthropicBackend
    return cls(model, base_url=base_url, api_key=api_key, timeout=timeout)
