"""Model backends through the real SDKs against scripted loopback endpoints."""

from __future__ import annotations

import io

import pytest
from _agent_fakes import FakeEndpoint, Script
from PIL import Image

from adsl_mcp.agents.backends import (
    AnthropicBackend,
    BackendError,
    ImagePart,
    Message,
    NotConfigured,
    OpenAIBackend,
    backend_from_env,
)

# slow: SDK round trips with images: 10-17 s a test
pytestmark = pytest.mark.slow

SYSTEM = "role: planner\nYou plan."


def _png(w: int = 8, h: int = 6) -> ImagePart:
    buf = io.BytesIO()
    Image.new("RGB", (w, h), (200, 10, 10)).save(buf, format="PNG")
    return ImagePart(buf.getvalue(), "image/png", width=w, height=h)


@pytest.mark.parametrize("flavour", ["openai", "anthropic"])
async def test_backend_round_trip_with_image(flavour):
    script = Script({"planner": ["hello from the model"]})
    with FakeEndpoint(script, flavour) as fake:
        backend = backend_from_env(env=fake.env())
        assert isinstance(backend, OpenAIBackend if flavour == "openai" else AnthropicBackend)
        reply = await backend.complete(SYSTEM, [Message("user", ["describe this", _png()])], max_tokens=64)
    assert reply.text == "hello from the model"
    assert reply.input_tokens in (11, 13) and reply.output_tokens in (7, 5)
    (call,) = script.calls
    assert call.role == "planner" and call.system == SYSTEM
    assert call.texts == ["describe this"] and call.images == 1


@pytest.mark.parametrize("flavour", ["openai", "anthropic"])
async def test_unreachable_endpoint_is_a_backend_error(flavour):
    env = {
        "ADSL_LLM_PROVIDER": flavour,
        "ADSL_LLM_BASE_URL": "http://127.0.0.1:9",
        "ADSL_LLM_MODEL": "m",
        "ADSL_LLM_API_KEY": "k",
    }
    backend = backend_from_env(env=env)
    backend._client = backend._client.with_options(max_retries=0, timeout=2.0)
    with pytest.raises(BackendError, match=f"{flavour} endpoint failed"):
        await backend.complete(SYSTEM, [Message("user", ["hi"])], max_tokens=8)


def test_nothing_configured_names_the_variables():
    with pytest.raises(NotConfigured) as exc:
        backend_from_env(ctx=None, env={})
    text = str(exc.value)
    for name in ("ADSL_LLM_PROVIDER", "ADSL_LLM_MODEL", "ADSL_LLM_API_KEY", "ADSL_LLM_BASE_URL", "sampling"):
        assert name in text


# Credentials the SDKs find on their own; the tests below must not see the machine's.
SDK_CREDENTIALS = (
    "OPENAI_API_KEY",
    "OPENAI_ADMIN_KEY",
    "ANTHROPIC_API_KEY",
    "ANTHROPIC_AUTH_TOKEN",
    "ANTHROPIC_PROFILE",
    "ANTHROPIC_IDENTITY_TOKEN",
    "ANTHROPIC_IDENTITY_TOKEN_FILE",
)


@pytest.fixture
def no_sdk_credentials(monkeypatch, tmp_path):
    for name in (*SDK_CREDENTIALS, "ANTHROPIC_CONFIG_DIR"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))  # no credential profile in ~/.config/anthropic either


OPENAI_M = {"ADSL_LLM_PROVIDER": "openai", "ADSL_LLM_MODEL": "m"}
ANTHROPIC_M = {"ADSL_LLM_PROVIDER": "anthropic", "ADSL_LLM_MODEL": "m"}
KEYED = {**OPENAI_M, "ADSL_LLM_API_KEY": "k"}


@pytest.mark.parametrize(
    "env, needle",
    [
        ({"ADSL_LLM_PROVIDER": "gemini"}, "'gemini' is not one of openai, anthropic, sampling"),
        ({"ADSL_LLM_PROVIDER": "openai"}, "needs ADSL_LLM_MODEL"),
        ({"ADSL_LLM_PROVIDER": "sampling"}, "ADSL_LLM_PROVIDER=sampling, but no MCP client request"),
        (OPENAI_M, "ADSL_LLM_PROVIDER=openai, but no API key is set .*OPENAI_API_KEY.*Set ADSL_LLM_API_KEY"),
        (ANTHROPIC_M, "ADSL_LLM_PROVIDER=anthropic, but no API key is set .*ANTHROPIC_API_KEY.*Set ADSL_LLM_API_KEY"),
        ({**KEYED, "ADSL_LLM_TIMEOUT": "abc"}, "ADSL_LLM_TIMEOUT='abc' is not a number of seconds: set a positive"),
        ({**KEYED, "ADSL_LLM_TIMEOUT": "-5"}, "ADSL_LLM_TIMEOUT='-5' is not a number of seconds"),
        ({**KEYED, "ADSL_LLM_TIMEOUT": "nan"}, "ADSL_LLM_TIMEOUT='nan' is not a number of seconds"),
    ],
)
def test_bad_configuration_is_explained(env, needle, no_sdk_credentials):
    with pytest.raises(NotConfigured, match=needle):
        backend_from_env(env=env)


def test_a_missing_credential_profile_is_a_missing_key(no_sdk_credentials, monkeypatch, tmp_path):
    monkeypatch.setenv("ANTHROPIC_CONFIG_DIR", str(tmp_path))  # the SDK then insists on a profile there
    with pytest.raises(NotConfigured, match="no API key is set .* no other credential .*Config file not found"):
        backend_from_env(env=ANTHROPIC_M)


def test_keys_the_sdks_find_themselves_are_enough(no_sdk_credentials, monkeypatch):
    # A local OpenAI-compatible server needs no key at all.
    assert isinstance(backend_from_env(env={**OPENAI_M, "ADSL_LLM_BASE_URL": "http://127.0.0.1:9/v1"}), OpenAIBackend)
    monkeypatch.setenv("OPENAI_API_KEY", "from-the-sdk-variable")
    assert isinstance(backend_from_env(env=OPENAI_M), OpenAIBackend)
    monkeypatch.setenv("ANTHROPIC_API_KEY", "from-the-sdk-variable")
    assert isinstance(backend_from_env(env=ANTHROPIC_M), AnthropicBackend)
    assert backend_from_env(env={**KEYED, "ADSL_LLM_TIMEOUT": " 12.5 "})._client.timeout == 12.5


async def test_an_sdk_that_cannot_send_the_request_is_a_backend_error(no_sdk_credentials):
    # The anthropic SDK only notices missing credentials when it builds the first request, and
    # says so with a TypeError; the loop stops cleanly only on a BackendError.
    backend = backend_from_env(env={**ANTHROPIC_M, "ADSL_LLM_API_KEY": "k", "ADSL_LLM_BASE_URL": "http://127.0.0.1:9"})
    backend._client.api_key = None  # as a client that resolved no credential is
    with pytest.raises(BackendError, match="anthropic endpoint failed: TypeError: .*authentication"):
        await backend.complete(SYSTEM, [Message("user", ["hi"])], max_tokens=8)


async def test_openai_reasoning_models_get_max_completion_tokens():
    script = Script({"planner": ["ok"]})
    with FakeEndpoint(script, "openai", strict_limits=True) as fake:
        backend = backend_from_env(env=fake.env())
        for _ in range(2):
            assert (await backend.complete(SYSTEM, [Message("user", ["hi"])], max_tokens=8)).text == "ok"
    assert len(script.calls) == 2 and backend._limit_param == "max_completion_tokens"
