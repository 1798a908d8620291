"""Sandboxed execution of untrusted aDSL programs.

``Sandbox(SandboxConfig(...)).run(source) -> SandboxRun``. Each run gets a
fresh process forked from a pre-loaded zygote and sealed with rlimits,
Landlock and seccomp (plus a network namespace and bubblewrap where the
kernel allows) before the program's first line; the parent enforces the
wall-clock deadline and output caps. Only JSON and scene bytes come back.
"""

from adsl_mcp.sandbox.config import SandboxConfig
from adsl_mcp.sandbox.result import ProgramError, SandboxRun
from adsl_mcp.sandbox.sandbox import Sandbox

__all__ = ["ProgramError", "SandboxRun", "Sandbox", "SandboxConfig"]
