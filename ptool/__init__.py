"""ptool: learn how a tool affords by simulating 3D models from the web.

A reproduction of Abelha & Guerin (IROS 2017), one subpackage per part of the paper:
`ptool.geometry` (superquadrics, fitting, segmentation, p-tools), `ptool.sim` (the task worlds
in PyBullet), `ptool.learning` (calibration, augmentation, balancing, Gaussian-process task
functions), `ptool.assessment` (our method and ScW on a new cloud), `ptool.evaluation` (rating
the test tools, Tables I-III), `ptool.data` (datasets, labels, test sets, ingesting web models),
`ptool.reporting` (figures, the index page) and `ptool.pipeline` (the notebook runner), over a
small core (`cpu`, `errors`, `tasks`, `io`, `paths`, `progress`, `sources`).

The public names below are imported on first use, so ``import ptool`` (or any one
subpackage) does not load the rest of the package. Importing ptool first pins numpy's and
OpenBLAS's CPU kernels (`ptool.cpu`), so that x86-64 machines compute the same figures.
"""
import importlib

from ptool import cpu

cpu.pin()

_PUBLIC = {
    "PtoolError": "ptool.errors", "Cloud": "ptool.io", "load_cloud": "ptool.io",
    "TASKS": "ptool.tasks", "Task": "ptool.tasks", "get_task": "ptool.tasks",
    "load_labels": "ptool.data.labels", "ingest": "ptool.data.ingest",
    "Superquadric": "ptool.geometry.superquadric",
    "inside_outside": "ptool.geometry.superquadric",
    "sample_superquadric": "ptool.geometry.superquadric",
    "superquadric_mesh": "ptool.geometry.superquadric",
    "fit_superquadric": "ptool.geometry.fitting", "extract_ptools": "ptool.geometry.extraction",
    "PTool": "ptool.geometry.ptool", "render_ptool": "ptool.geometry.ptool",
    "simulate": "ptool.sim.run", "simulate_many": "ptool.sim.batch",
    "TaskFunction": "ptool.learning.gp",
    "Assessment": "ptool.assessment.assess", "assess": "ptool.assessment.assess",
}
__all__ = sorted(_PUBLIC)


def __getattr__(name: str):
    if name not in _PUBLIC:
        raise AttributeError(f"module 'ptool' has no attribute {name!r}")
    value = getattr(importlib.import_module(_PUBLIC[name]), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_PUBLIC))
