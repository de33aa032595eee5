"""ToolWeb clouds assessed as test scans: their candidates and automatic ScW descriptors.

Each cloud is read as a test scan would be (points and normals; its given segments ignored)
and its candidate p-tools are extracted by `assess.candidates`; the ScW descriptors come from
the best automatic segmentation those candidates were extracted from (one segmentation per
cloud). The candidates stage computes them once: the learning stage calibrates the thresholds
on the task function's chosen candidate of each labelled tool, and the validate stage rates the
held-out tools from them.

On disk (``data/candidates``): ``toolweb.parquet``, every tool's candidate table
(`extraction.TABLE_COLUMNS` + ``labeling``; ``cloud`` is the tool), ``scw_auto.npz``, one array
of ScW descriptors per tool, and ``errors.csv``, the tools that could not be assessed.
"""
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.assessment.candidates import candidates
from ptool.errors import PtoolError
from ptool.assessment.scw import scw_descriptors
from ptool.io import Cloud, atomic_write, load_cloud, write_text
from ptool.progress import progress


def _scan_inputs(item: tuple) -> tuple:
    """(tool, its candidate table or None, its ScW descriptors or None, the error) of one
    cloud assessed as a test scan (runs in a worker process)."""
    tool, path, mass_kg, seed, view = item
    try:
        cloud = load_cloud(path)
        scan = Cloud(cloud.points, cloud.normals)          # its given segments are ignored
        found = candidates(scan, mass_kg, None, seed, name=tool, view=view)
        return tool, found.table, scw_descriptors(scan, found.labelings[0], seed, tool), ""
    except PtoolError as exc:
        return tool, None, None, str(exc)


def assess_clouds(clouds: dict[str, tuple], seed: int, workers: int = 2, view=None) -> tuple:
    """Every cloud's candidates and ScW descriptors, as a test scan gets them.

    ``clouds`` maps tool -> (path, mass kg); ``view``: for one-sided scans, the (3,)
    direction towards their camera (`candidates.candidates`). Returns (candidate table of
    every tool, dict tool -> descriptors, errors as "tool: reason" strings).
    """
    items = [(tool, str(path), mass, seed, view) for tool, (path, mass) in sorted(clouds.items())]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            results = list(progress(pool.map(_scan_inputs, items), len(items), "scans"))
    else:
        results = [_scan_inputs(item) for item in progress(items, desc="scans")]
    tables = [t for _, t, _, _ in results if t is not None]
    table = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    descs = {tool: d for tool, _, d, _ in results if d is not None}
    return table, descs, [f"{tool}: {e}" for tool, _, _, e in results if e]


def save_scans(folder, table: pd.DataFrame, descriptors: dict, errors: list[str]) -> None:
    """Write `assess_clouds`'s result to ``folder`` (see the module docstring)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with atomic_write(folder / "toolweb.parquet") as tmp:
        table.to_parquet(tmp)
    with atomic_write(folder / "scw_auto.npz") as tmp:
        np.savez(tmp, **descriptors)
    rows = [e.split(": ", 1) for e in errors]
    write_text(folder / "errors.csv",
               pd.DataFrame(rows, columns=["tool", "reason"]).to_csv(index=False))


def load_scans(folder) -> tuple[pd.DataFrame, dict]:
    """The candidate table and ScW descriptors `save_scans` wrote (no pickle is read)."""
    folder = Path(folder)
    table_path, desc_path = folder / "toolweb.parquet", folder / "scw_auto.npz"
    if not table_path.is_file() or not desc_path.is_file():
        raise PtoolError(f"{folder}: no assessed ToolWeb scans; run the candidates stage first")
    with np.load(desc_path, allow_pickle=False) as z:
        descriptors = {tool: z[tool] for tool in z.files}
    return pd.read_parquet(table_path), descriptors
