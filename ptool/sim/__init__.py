"""The five task worlds in PyBullet (see ptool.simulate for the public API).

Modules: tool_body (p-tool -> convex pieces with mass), placement (task frames), world (client,
table, tool rig; imported first so pybullet's start-up chatter on stdout is silenced), one
module per task (hammering, lifting, rolling, cutting, scooping) and scene (rendered images).
"""
from . import world  # noqa: F401
