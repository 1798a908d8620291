"""MCP tools, one module per concept; ``register_all`` adds them to a server."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mcp.server.mcpserver import MCPServer

    from adsl_mcp.app import App


def register_all(mcp: MCPServer, app: App) -> None:
    from adsl_mcp.tools import analysis, exports, programs, views

    programs.register(mcp, app)
    views.register(mcp, app)
    analysis.register(mcp, app)
    exports.register(mcp, app)
