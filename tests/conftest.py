"""Fixtures shared by the tests that drive a real App and MCP server.

Each test module gets its own store and sandbox (module scope). A module
sets ``APP_WORKERS = n`` for more sandbox workers, or defines its own
``app`` fixture, which ``server`` then wraps.
"""

from __future__ import annotations

import os
import tempfile

import pytest
from hypothesis import settings

# CI runs the property tests on fixed examples (derived from each test's name),
# so a landing never depends on a lucky draw; locally they explore at random.
# Stored convex decompositions (adsl.export.hull_store): one fresh store per
# test session, shared by its worker processes, never the user's own.
os.environ.setdefault("ADSL_CACHE_DIR", tempfile.mkdtemp(prefix="adsl-test-cache-"))

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("HYPOTHESIS_PROFILE"):
    settings.load_profile(os.environ["HYPOTHESIS_PROFILE"])


@pytest.fixture(scope="module")
def app(request, tmp_path_factory):
    """An App over a fresh workspace (one sandbox worker unless the module says)."""
    from adsl_mcp.app import App
    from adsl_mcp.config import ServerConfig

    workers = getattr(request.module, "APP_WORKERS", 1)
    app = App(ServerConfig(workspace=tmp_path_factory.mktemp("ws"), workers=workers))
    yield app
    app.close()


@pytest.fixture(scope="module")
def server(app):
    """The MCP server over ``app``, for the SDK's in-memory ``Client``."""
    from adsl_mcp.server import build_server

    return build_server(app.config, app=app)
