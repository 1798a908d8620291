"""The interactive 3D viewer: a three.js page for aDSL scenes.

It serves as a local page (``adsl view``), as routes on the MCP server's HTTP
app (``/view/{asset_id}/``), and as an MCP App (``ui://adsl/viewer``).
"""
