"""ptool: learn how a tool affords by simulating 3D models from the web.

A reproduction of Abelha & Guerin (IROS 2017): p-tools (superquadric abstractions of tools),
task simulations in PyBullet, Gaussian-process task functions, and assessment of new tools.
"""
from .errors import PtoolError
from .io import Cloud, load_cloud
from .labels import load_labels
from .tasks import TASKS
from .superquadric import Superquadric, inside_outside, sample_superquadric, superquadric_mesh
from .fitting import fit_superquadric
from .ptools import PTool, render_ptool
from .extraction import extract_ptools
from .simulate import simulate
from .batch import simulate_many
from .gp import TaskFunction
from .assess import Assessment, assess
from .ingest import ingest

__all__ = ["Assessment", "Cloud", "PTool", "PtoolError", "Superquadric", "TASKS",
           "TaskFunction", "assess", "extract_ptools", "fit_superquadric", "ingest",
           "inside_outside", "load_cloud", "load_labels", "render_ptool",
           "sample_superquadric", "simulate", "simulate_many", "superquadric_mesh"]
