"""The optional built-in agents: Planner, Coder, Debugger, Image Critic, Code Critic.

``register(mcp, app)`` adds the ``plan_asset``, ``critique_asset``,
``create_asset`` and ``edit_asset`` tools and the trace resource. Importing
this package is cheap; the model SDKs load only when a backend is built.
"""

from __future__ import annotations

from typing import Any

__all__ = ["register"]


def register(mcp: Any, app: Any) -> None:
    from adsl_mcp.agents.tools import register as _register

    _register(mcp, app)
