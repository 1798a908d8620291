"""python -m adsl_mcp: the MCP server (same as adsl-mcp)."""

from adsl_mcp.server import main

main()
