"""The task simulations (paper, Section IV-A): five task worlds in PyBullet.

`tool_body` (a p-tool -> convex pieces with mass), `placement` (the task frames: how a p-tool
is oriented in a world), `world` (client, table, the tool rig; imported first so pybullet's
start-up chatter on stdout is silenced), one module per task world (`hammering`, `lifting`,
`rolling`, `cutting`, `scooping`), `run` (one p-tool in one world: `simulate`) and `batch`
(many p-tools on Dask in resumable chunks: `simulate_many`). Uses `ptool.geometry` and the core.
"""
from . import world  # noqa: F401
