"""adsl-mcp: the MCP server, sandbox, store, agent loop and CLIs around aDSL."""

__version__ = "0.1.0"
