"""ptool: learn how a tool affords by simulating 3D models from the web.

A reproduction of Abelha & Guerin (IROS 2017): p-tools (superquadric abstractions of tools),
task simulations in PyBullet, Gaussian-process task functions, and assessment of new tools.
"""
from .errors import PtoolError
from .io import Cloud, load_cloud
from .labels import TASKS, load_labels

__all__ = ["Cloud", "PtoolError", "TASKS", "load_cloud", "load_labels"]
