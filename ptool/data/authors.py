"""Readers of the authors' own ToolWeb files: their p-tools and their Gazebo training runs.

ToolWeb ships the authors' extracted p-tools (``extracted_ptools_22-Nov-2017.mat``), their
training sets (``<task>_training_data_*.mat``: X = p-tools in their 25-number layout, Y = the
simulated value) and their raw per-trial outputs (``output_*.txt``, a failed run is negative).
Their 25-number rows carry bending after each part's taper; the columns
`AUTHORS_BENDING_COLUMNS` are dropped to give the paper's 21 numbers (`VECTOR_NAMES`).
"""
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.errors import PtoolError
from ptool.geometry.ptool import AUTHORS_BENDING_COLUMNS, VECTOR_NAMES

EXTRACTED_PTOOLS = "extracted_ptools_22-Nov-2017.mat"
RAW_OUTPUTS = {"lifting_pancake": "output_3dwh_training_lifting_pancake.txt",
               "rolling_dough": "output_3dwh_training_rolling_dough.txt",
               "cutting_lasagna": "output_3dwh_training_cutting_lasagna.txt",
               "scooping_grains": "output_scooping.txt"}


def _loadmat(path: Path, **kw) -> dict:
    import scipy.io as sio

    try:
        return sio.loadmat(str(path), **kw)
    except (OSError, ValueError, KeyError) as exc:
        raise PtoolError(f"{path}: cannot read the authors' file ({exc})") from exc


def load_authors_ptools(path) -> pd.DataFrame:
    """The authors' extracted p-tools (``extracted_ptools_*.mat``): one row of `VECTOR_NAMES`
    per p-tool."""
    rows = _loadmat(path, variable_names=["all_ptools"])["all_ptools"]
    return pd.DataFrame(np.delete(rows, AUTHORS_BENDING_COLUMNS, axis=1), columns=VECTOR_NAMES)


def parse_raw_outputs(path: Path) -> list[list[float]]:
    """Per p-tool lists of the authors' run outputs (negative = failed run)."""
    blocks, current = [], None
    for line in open(path):
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "start_trial":
            current = []
        elif fields[0] == "end_trial":
            blocks.append(current)
            current = None
        elif current is not None:
            current.append(float(fields[0]))
    return blocks


def training_runs(task: str, toolweb_dir: Path):
    """(X (n, 21), Y (n,), failed (n,) bool) of the authors' training runs of ``task``, or None
    when ToolWeb holds none (hammering)."""
    files = sorted(Path(toolweb_dir).glob(f"{task}_training_data_*.mat"))
    if not files:
        return None
    m = _loadmat(files[0])
    X = np.delete(m["X"], AUTHORS_BENDING_COLUMNS, axis=1)
    Y = m["Y"].ravel().astype(float)
    blocks = parse_raw_outputs(Path(toolweb_dir) / RAW_OUTPUTS[task])
    failed = np.array([len(b) > 0 and all(v < 0 for v in b) for b in blocks])
    return X, Y, failed


def training_ptools(toolweb_dir: Path) -> pd.DataFrame:
    """The authors' 1564 training p-tools: `VECTOR_NAMES`, grasp_kind, action_kind.

    Part kinds are not stored explicitly, but the second bending column of each part (25-column
    layout, columns 8 and 17) is 0 or -1, and exactly when it is -1 the part has e2 = 1 and no
    bending: -1 is read as the authors' superparaboloid flag."""
    X25 = _loadmat(sorted(Path(toolweb_dir).glob("cutting_lasagna_training_data_*.mat"))[0])["X"]
    table = pd.DataFrame(np.delete(X25, AUTHORS_BENDING_COLUMNS, axis=1), columns=VECTOR_NAMES)
    table["grasp_kind"] = np.where(X25[:, 8] == -1, "superparaboloid", "superquadric")
    table["action_kind"] = np.where(X25[:, 17] == -1, "superparaboloid", "superquadric")
    return table


def cloud_of_rows(toolweb_dir: Path) -> np.ndarray:
    """(1564,) name of the ToolWeb cloud each of the authors' training p-tools comes from
    ("" where none matches)."""
    m = _loadmat(Path(toolweb_dir) / EXTRACTED_PTOOLS)
    every = m["all_ptools"]
    cloud = np.array([""] * len(every), dtype=object)
    for j in range(m["ptools"].shape[1]):
        name = str(m["pcl_filenames"][j, 0][0]).replace(".ply", "")
        rows = np.asarray(m["ptools"][0, j])
        if rows.ndim != 2 or rows.shape[1] != every.shape[1]:
            continue
        for r in rows:
            for h in np.flatnonzero(np.all(np.isclose(every, r, atol=1e-9), axis=1)):
                if cloud[h] == "":
                    cloud[h] = name
    return cloud
