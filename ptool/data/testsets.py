"""The paper's three test sets, built from the ToolArtec scans.

- **ToolArtec**: every ToolArtec scan present in ``data/raw/toolartec`` (22 of the 50; the
  mirror lacks 28), as points with normals and faces.
- **SmallArtec**: 13 of those tools (`SMALLARTEC_TOOLS`). The paper's 13 are not public;
  ours were chosen once, by a greedy search then single swaps, among the 20 scans that have
  faces (the Kinect simulation needs a mesh), to cover every rating of every task that the
  22 scans hold (hammering, lifting and cutting 1-4; rolling 1, 2 and 4: no scan is rated
  3 for rolling), ties broken by the most even rating histogram. Rating counts 1/2/3/4 of
  the 13: hammering 5/5/2/1, lifting 4/4/3/2, rolling 8/4/0/1, cutting 1/4/3/5.
- **ToolKinect**: the simulated Kinect v2 scan (`ptool.data.kinect.simulate_kinect_scan`) of the
  same 13 meshes.

Each builder writes ``<out_dir>/<name>/<tool>.ply`` and ``<out_dir>/<name>/index.csv`` with
columns tool, path (relative to the repository root), mass_kg (from the labels), n_points.
"""
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.errors import PtoolError
from ptool.io import Cloud, atomic_write, load_cloud, save_ply
from ptool.progress import progress

SMALLARTEC_TOOLS = (
    "adjustablespanner_artec", "bottleopener_artec", "can_artec", "chopstick_artec",
    "forkbig_artec", "knifekitchen2_artec", "knifekitchen3_artec", "pencil_artec",
    "ricespoon_artec", "siliconespoon_artec", "spatulaplasticgap_artec",
    "spatulawoodgap1_artec", "woodenspoon2_artec",
)
INDEX_COLUMNS = ["tool", "path", "mass_kg", "n_points"]


def _dirs(raw_dir, out_dir, root):
    """(root, raw, out) folders; relative folders are taken from ``root``."""
    root = Path(root)
    return root, root / raw_dir, root / out_dir


def artec_masses(raw_dir: Path) -> dict:
    """{tool: mass_kg} of the ToolArtec tools, from the labels."""
    from ptool.data.labels import load_labels

    labels = load_labels(raw_dir)
    artec = labels[labels.dataset == "toolartec"]
    return artec.groupby("tool").mass_kg.first().to_dict()


def _write_index(rows: list[dict], folder: Path) -> pd.DataFrame:
    index = pd.DataFrame(rows, columns=INDEX_COLUMNS).sort_values("tool").reset_index(drop=True)
    with atomic_write(folder / "index.csv") as tmp:
        index.to_csv(tmp, index=False, float_format="%.6g")
    return index


def _relative(path: Path, root: Path) -> str:
    try:
        return path.resolve().relative_to(root.resolve()).as_posix()
    except ValueError:
        return str(path)


def _artec_tools(raw: Path, tools) -> list[str]:
    available = sorted(p.stem.lower() for p in (raw / "toolartec").glob("*.ply"))
    if not available:
        raise PtoolError(f"{raw / 'toolartec'}: no scans; run the datasets stage first")
    if tools is None:
        return available
    missing = sorted(set(tools) - set(available))
    if missing:
        raise PtoolError(f"ToolArtec scans not found in {raw / 'toolartec'}: "
                         f"{', '.join(missing)}; available: {', '.join(available)}")
    return list(tools)


def _copy_scans(name: str, tools, raw_dir, out_dir, root) -> pd.DataFrame:
    root, raw, out = _dirs(raw_dir, out_dir, root)
    tools = _artec_tools(raw, tools)
    masses = artec_masses(raw)
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for tool in progress(tools, desc=name):
        scan = load_cloud(raw / "toolartec" / f"{tool}.ply")
        path = folder / f"{tool}.ply"
        # The scans' segm property is a placeholder (every point 1): not carried over.
        save_ply(Cloud(scan.points, scan.normals, scan.faces), path)
        rows.append({"tool": tool, "path": _relative(path, root),
                     "mass_kg": masses.get(tool, np.nan), "n_points": len(scan)})
    return _write_index(rows, folder)


def build_toolartec(raw_dir, out_dir, tools=None, root=".") -> pd.DataFrame:
    """Write the ToolArtec test set (every available scan, or ``tools``); return its index.

    ``raw_dir`` and ``out_dir`` may be relative to ``root`` (the repository root), and the
    index's paths are relative to it.
    """
    return _copy_scans("toolartec", tools, raw_dir, out_dir, root)


def build_smallartec(raw_dir, out_dir, tools=SMALLARTEC_TOOLS, root=".") -> pd.DataFrame:
    """Write the SmallArtec test set (``tools``, default `SMALLARTEC_TOOLS`); return its index.
    Folders as in `build_toolartec`."""
    return _copy_scans("smallartec", tools, raw_dir, out_dir, root)


def build_toolkinect(raw_dir, out_dir, tools=SMALLARTEC_TOOLS, seed: int = 0, root=".",
                     **kinect) -> pd.DataFrame:
    """Write the ToolKinect test set: a simulated Kinect scan of each ToolArtec mesh in ``tools``.

    ``kinect`` is passed to `ptool.data.kinect.simulate_kinect_scan` (n_views, distance_m, ...);
    every tool is scanned with the same ``seed``. Folders as in `build_toolartec`.
    """
    from ptool.data.kinect import simulate_kinect_scan

    root, raw, out = _dirs(raw_dir, out_dir, root)
    tools = _artec_tools(raw, tools)
    masses = artec_masses(raw)
    folder = out / "toolkinect"
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    for tool in progress(tools, desc="toolkinect"):
        mesh = load_cloud(raw / "toolartec" / f"{tool}.ply")
        if mesh.faces is None or len(mesh.faces) == 0:
            raise PtoolError(f"{tool}: the ToolArtec scan has no faces, so it cannot be "
                             "raycast; choose tools with meshes for ToolKinect")
        scan = simulate_kinect_scan(mesh, seed=seed, **kinect)
        path = folder / f"{tool}.ply"
        save_ply(scan, path)
        rows.append({"tool": tool, "path": _relative(path, root),
                     "mass_kg": masses.get(tool, np.nan), "n_points": len(scan)})
    return _write_index(rows, folder)


def rating_coverage(tools, raw_dir) -> pd.DataFrame:
    """Count of each rating (1-4) per task among ``tools`` (ToolArtec labels in ``raw_dir``)."""
    from ptool.data.labels import load_labels

    labels = load_labels(raw_dir)
    chosen = labels[(labels.dataset == "toolartec") & labels.tool.isin(list(tools))]
    table = chosen.groupby(["task", "rating"]).size().unstack(fill_value=0)
    return table.reindex(columns=[1, 2, 3, 4], fill_value=0)
