"""Tests that drive outside tools (node, Chromium, check_urdf) skip without them locally.

In CI (``ADSL_REQUIRE_TOOLS`` set to anything but "" or "0") a missing tool
is a failure instead: a green run must mean those checks really ran.
"""

from __future__ import annotations

import functools
import os

import pytest

REQUIRE_TOOLS = os.environ.get("ADSL_REQUIRE_TOOLS", "") not in ("", "0")


def missing_tool(reason: str) -> None:
    """Skip the running test, or fail it when CI requires every tool."""
    if REQUIRE_TOOLS:
        pytest.fail(f"{reason} (ADSL_REQUIRE_TOOLS={os.environ['ADSL_REQUIRE_TOOLS']} forbids skipping)", pytrace=False)
    pytest.skip(reason)


def needs(available: bool, reason: str):
    """Decorator: run the test only when ``available``, else :func:`missing_tool`."""
    if available:
        return lambda test: test

    def decorate(test):
        @functools.wraps(test)
        def unavailable(*args, **kwargs):
            missing_tool(reason)

        return unavailable

    return decorate
