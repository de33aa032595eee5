"""Simulated Kinect scans of ToolWeb's own meshes: training data that looks like a test scan.

A ToolWeb cloud is a clean web model: every side sampled, thin parts whole, no noise. A test
scan is not (the underside is never seen, depth noise thickens thin blades, narrow parts are
lost). The validate stage's folds rate held-out tools from their clean clouds, so no choice
made there can see that gap. Here every labelled ToolWeb mesh is scanned as the ToolKinect
test set's meshes are (`ptool.data.kinect.simulate_kinect_scan`, Kinect v2 defaults unless
``kinect`` says otherwise, one seed for every tool); the validate stage also rates each
held-out tool from its scan. ToolWeb is the training data, so choices may be made on these
scans; the test sets are not read.
"""
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ptool.data.kinect import simulate_kinect_scan
from ptool.errors import PtoolError
from ptool.io import atomic_write, load_cloud, save_ply
from ptool.progress import progress


def scan_mesh(item: tuple) -> tuple[str, int, str]:
    """(tool, points written, error) of one mesh's simulated scan: ``item`` is (tool, mesh
    path, out path, seed, kinect options); a mesh that cannot be scanned writes nothing and
    gives its reason (runs in a worker process)."""
    tool, mesh_path, out_path, seed, kinect = item
    try:
        scan = simulate_kinect_scan(load_cloud(mesh_path), seed=seed, **kinect)
    except PtoolError as exc:
        return tool, 0, str(exc)
    with atomic_write(out_path) as tmp:
        save_ply(scan, tmp)
    return tool, len(scan), ""


def scan_meshes(meshes: dict[str, Path], folder, seed: int = 0, workers: int = 2,
                kinect: dict | None = None) -> tuple[dict[str, Path], dict[str, int], list[str]]:
    """Scan each mesh (tool -> .ply path) into ``folder``/<tool>.ply in ``workers`` processes.

    Returns (tool -> its scan's path, tool -> its scan's number of points, errors as
    "tool: reason" strings). The scans do not depend on ``workers``.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    items = [(tool, str(path), folder / f"{tool}.ply", seed, dict(kinect or {}))
             for tool, path in sorted(meshes.items())]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            results = list(progress(pool.map(scan_mesh, items), len(items), "kinect scans"))
    else:
        results = [scan_mesh(item) for item in progress(items, desc="kinect scans")]
    scanned = [(tool, n) for tool, n, error in results if not error]
    return ({tool: folder / f"{tool}.ply" for tool, _ in scanned}, dict(scanned),
            [f"{tool}: {error}" for tool, _, error in results if error])
