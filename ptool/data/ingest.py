"""Turn a 3D model from the web into a segmented tool cloud like ToolWeb's.

`ingest` follows the authors' preparation of web models (REFERENCE, "Category priors"):

1. Read the mesh (OBJ / STL / PLY / OFF; `ptool.io.load_cloud`) and clean it with Open3D
   (duplicated and unreferenced vertices, degenerate and duplicated triangles).
2. **Units and size**: the model's length (largest principal extent) is compared with the
   category's size range ``[min, max]`` in metres. If it is out of range but would be in range
   read as centimetres or millimetres, it is converted (and the result says so); whatever is
   still out of range is then scaled to the nearest end of the range (also reported).
3. **Up-sample** with Poisson-disk sampling (``n_points``, default 5000) and **re-mesh** with
   ball pivoting, radii 1, 2 and 4 times the mean nearest-neighbour distance, so every
   ingested model has an even density whatever the source's tessellation.
4. **Segment** automatically (`ptool.geometry.segmentation.segment_cloud`, best segmentation) and write
   a PLY in ToolWeb's layout: vertices with normals and a ``segm`` property (1-based), faces.

Non-manifold input, decided: by default it is **repaired and warned about**, not refused.
Sampling and ball pivoting only need triangles with area, so non-manifold edges (more than
two triangles on an edge) are dropped by Open3D's ``remove_non_manifold_edges``, a
`UserWarning` is issued and ``IngestResult.repairs`` lists what was done. With
``non_manifold="error"`` such a mesh raises `PtoolError` instead. A mesh with no faces,
fewer than 4 vertices, no area left after cleaning, or an unknown category always raises
`PtoolError` with what to do.
"""
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ptool.errors import PtoolError
from ptool.io import Cloud, check_output, load_cloud, save_ply

# Size range (largest dimension, metres) per category. Maximum sizes of hammer, frying pan,
# mug, rolling pin and spatula are the authors' (REFERENCE); the rest, and every minimum,
# are ours, chosen to contain the ToolWeb models of each category and common real tools.
DEFAULT_CATEGORY_SIZE_M = {
    "hammer": [0.2, 0.4],
    "frying_pan": [0.3, 0.5],
    "mug": [0.08, 0.15],
    "rolling_pin": [0.25, 0.4],
    "spatula": [0.2, 0.3],
    "knife": [0.15, 0.45],
    "spoon": [0.1, 0.3],
    "fork": [0.12, 0.3],
    "ladle": [0.12, 0.4],
    "bottle": [0.15, 0.45],
    "bowl": [0.1, 0.3],
    "pen": [0.1, 0.2],
    "chopstick": [0.18, 0.3],
    "plate": [0.15, 0.5],
    "skillet": [0.3, 0.5],
    "squeegee": [0.15, 0.5],
    "mallet": [0.25, 0.45],
    "meshspatula": [0.25, 0.4],
}
# Other spellings (ToolWeb's file names among them), after removing non-letters.
ALIASES = {
    "fryingpan": "frying_pan", "fyingpan": "frying_pan", "pan": "frying_pan",
    "rollingpin": "rolling_pin", "pencil": "pen",
    "tableknife": "knife", "kitchenknife": "knife", "breadknife": "knife",
    "chineseknife": "knife", "tablefork": "fork", "tablespoon": "spoon",
    "woodenspoon": "spoon", "cup": "mug",
}
UNITS = (("m", 1.0), ("cm", 0.01), ("mm", 0.001))
MIN_VERTICES = 4
BPA_RADII_REL = (1.0, 2.0, 4.0)


@dataclass(frozen=True, eq=False)
class IngestResult:
    """What `ingest` did.

    Attributes
    ----------
    path : Path of the written PLY (None when ``out`` was False)
    cloud : Cloud, points (n, 3) in metres with normals, faces and 0-based segments
    category : str, canonical category name
    unit : str, the unit the model was read in ("m", "cm" or "mm")
    unit_factor : float, metres per model unit applied (1, 0.01 or 0.001)
    size_scale : float, further scaling to bring the size into the category range (1 = none)
    size_m : float, final length (largest principal extent), metres
    size_range_m : (float, float), the category's range
    repairs : list of str, mesh repairs made (empty for a clean mesh)
    segmentation_error_m : float, mean fit distance of the chosen segmentation
    """

    path: Path | None
    cloud: Cloud
    category: str
    unit: str
    unit_factor: float
    size_scale: float
    size_m: float
    size_range_m: tuple
    repairs: list = field(default_factory=list)
    segmentation_error_m: float = float("nan")

    @property
    def n_segments(self) -> int:
        return int(self.cloud.segments.max()) + 1

    def summary(self) -> str:
        """One line for the command line."""
        parts = [f"{self.category}: {len(self.cloud)} points, {len(self.cloud.faces)} faces, "
                 f"{self.n_segments} segments, length {self.size_m:.3f} m"]
        if self.unit != "m":
            parts.append(f"read as {self.unit} (x{self.unit_factor:g})")
        if abs(self.size_scale - 1) > 1e-9:
            parts.append(f"rescaled x{self.size_scale:.3g} into {self.size_range_m[0]:g}-"
                         f"{self.size_range_m[1]:g} m")
        if self.repairs:
            parts.append("repaired: " + "; ".join(self.repairs))
        if self.path is not None:
            parts.append(f"-> {self.path}")
        return ", ".join(parts)


def _key(name: str) -> str:
    return re.sub(r"[^a-z]", "", str(name).lower())


def resolve_category(category: str, priors: dict | None = None) -> tuple[str, tuple[float, float]]:
    """Canonical name and ``(min, max)`` size range (m) of ``category``; PtoolError if unknown."""
    priors = DEFAULT_CATEGORY_SIZE_M if priors is None else priors
    table = {_key(k): k for k in priors}
    key = _key(category)
    if key not in table and key in ALIASES and _key(ALIASES[key]) in table:
        key = _key(ALIASES[key])
    if key not in table:
        raise PtoolError(f"unknown category '{category}'; known: {', '.join(sorted(priors))} "
                         "(add it with its size range under ingest.category_size_m in params.yaml)")
    name = table[key]
    try:
        lo, hi = (float(v) for v in priors[name])
    except (TypeError, ValueError) as exc:
        raise PtoolError(f"category '{name}': size range must be [min, max] in metres, "
                         f"got {priors[name]!r}") from exc
    if not 0 < lo <= hi:
        raise PtoolError(f"category '{name}': size range [{lo}, {hi}] must satisfy 0 < min <= max")
    return name, (lo, hi)


def principal_length(points: np.ndarray) -> float:
    """Largest extent of ``points`` along their principal axes (m, or the model's unit)."""
    centred = points - points.mean(0)
    axes = np.linalg.svd(centred, full_matrices=False)[2]
    return float(np.ptp(centred @ axes.T, axis=0).max())


def choose_scale(length: float, size_range: tuple[float, float]) -> tuple[str, float, float]:
    """Unit, unit factor and extra size scale that bring ``length`` into ``size_range``.

    Metres are kept when in range; otherwise centimetres or millimetres when that puts the
    length in range; otherwise the unit whose length is nearest the range (in log scale),
    then scaled to the nearest end of the range.
    """
    lo, hi = size_range
    for unit, factor in UNITS:
        if lo <= length * factor <= hi:
            return unit, factor, 1.0

    def gap(factor):
        size = length * factor
        return np.log(lo / size) if size < lo else np.log(size / hi)

    unit, factor = min(UNITS, key=lambda u: gap(u[1]))
    size = length * factor
    return unit, factor, float(np.clip(size, lo, hi) / size)


def _clean_mesh(cloud: Cloud, name: str, non_manifold: str):
    import open3d as o3d

    if cloud.faces is None or len(cloud.faces) == 0:
        raise PtoolError(f"{name}: the mesh has no faces; ingest needs a triangle mesh "
                         "(OBJ/STL/PLY/OFF with faces), not a bare point cloud")
    if len(cloud.points) < MIN_VERTICES:
        raise PtoolError(f"{name}: only {len(cloud.points)} vertices; a tool mesh needs at "
                         f"least {MIN_VERTICES} (a closed surface), typically thousands")
    mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(cloud.points),
                                     o3d.utility.Vector3iVector(cloud.faces.astype(np.int32)))
    repairs = []
    n_tri = len(mesh.triangles)
    mesh.remove_duplicated_vertices()
    mesh.remove_duplicated_triangles()
    mesh.remove_degenerate_triangles()
    mesh.remove_unreferenced_vertices()
    if len(mesh.triangles) < n_tri:
        repairs.append(f"removed {n_tri - len(mesh.triangles)} duplicated or degenerate triangles")
    if not mesh.is_edge_manifold(allow_boundary_edges=True):
        n_edges = len(np.asarray(mesh.get_non_manifold_edges(allow_boundary_edges=True)))
        if non_manifold == "error":
            raise PtoolError(f"{name}: the mesh is not manifold ({n_edges} edges shared by more "
                             "than two triangles); repair it (e.g. MeshLab 'Repair non "
                             "manifold edges') or ingest with non_manifold='repair'")
        before = len(mesh.triangles)
        mesh.remove_non_manifold_edges()
        mesh.remove_unreferenced_vertices()
        repairs.append(f"removed {before - len(mesh.triangles)} triangles on {n_edges} "
                       "non-manifold edges")
    tri = np.asarray(mesh.vertices)[np.asarray(mesh.triangles)]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum() \
        if len(tri) else 0.0
    if len(mesh.triangles) == 0 or not area > 0:
        raise PtoolError(f"{name}: no triangle with area is left after cleaning the mesh "
                         "(all faces degenerate or collinear); export the model again")
    if len(mesh.vertices) < MIN_VERTICES:
        raise PtoolError(f"{name}: only {len(mesh.vertices)} distinct vertices; a tool mesh "
                         f"needs at least {MIN_VERTICES}")
    return mesh, repairs


def resample(mesh, n_points: int, seed: int):
    """Poisson-disk sample ``n_points`` (with outward normals) and ball-pivot them into a mesh.

    Returns (points (n, 3), normals (n, 3), faces (k, 3)).
    """
    import open3d as o3d

    from ptool.geometry.segmentation import estimate_normals

    o3d.utility.random.seed(int(seed))
    mesh.compute_triangle_normals()
    mesh.compute_vertex_normals()
    pcd = mesh.sample_points_poisson_disk(int(n_points), init_factor=5)
    points = np.asarray(pcd.points, dtype=np.float64)
    if len(points) < MIN_VERTICES:
        raise PtoolError(f"Poisson-disk sampling gave {len(points)} points; the mesh is too "
                         "small or degenerate to ingest")
    # Web meshes' winding is often inconsistent: re-estimate and orient the normals.
    normals = estimate_normals(points)
    pcd.normals = o3d.utility.Vector3dVector(normals)
    spacing = float(np.mean(np.asarray(pcd.compute_nearest_neighbor_distance())))
    radii = o3d.utility.DoubleVector([r * spacing for r in BPA_RADII_REL])
    remeshed = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(pcd, radii)
    faces = np.asarray(remeshed.triangles, dtype=np.int64)
    if len(remeshed.vertices) != len(points):  # BPA keeps the cloud's points as vertices
        from scipy.spatial import cKDTree
        faces = cKDTree(points).query(np.asarray(remeshed.vertices))[1][faces]
    if len(faces) == 0:
        raise PtoolError("ball pivoting produced no triangles from the sampled points; "
                         "the mesh may be degenerate (flat or a line)")
    return points, normals, faces


def ingest(mesh_path: str | Path, category: str, out: str | Path | None = None,
           n_points: int = 5000, seed: int = 0, priors: dict | None = None,
           non_manifold: str = "repair", segment_kwargs: dict | None = None) -> IngestResult:
    """Prepare a web model of a tool as a segmented, metric cloud like ToolWeb's.

    Parameters
    ----------
    mesh_path : OBJ, STL, PLY or OFF triangle mesh, any unit (m, cm or mm are detected)
    category : tool category, a key of ``priors`` or a known alias ("frying pan", "tableknife")
    out : PLY to write; None writes ``<mesh stem>_ingested.ply`` beside the input; False
        writes nothing
    n_points : Poisson-disk sample size
    seed : seeds sampling and segmentation
    priors : {category: [min, max] metres}; default `DEFAULT_CATEGORY_SIZE_M` (params.yaml
        ``ingest.category_size_m``)
    non_manifold : "repair" (drop non-manifold edges, warn) or "error" (raise PtoolError)
    segment_kwargs : extra arguments for `ptool.geometry.segmentation.segment_cloud`

    Returns
    -------
    IngestResult, with the unit conversion and rescaling applied.
    """
    from ptool.geometry.segmentation import segment_cloud

    if non_manifold not in ("repair", "error"):
        raise PtoolError(f"non_manifold must be 'repair' or 'error', got {non_manifold!r}")
    if int(n_points) < 100:
        raise PtoolError(f"n_points = {n_points} is too few to describe a tool; use >= 100 "
                         "(default 5000)")
    name, size_range = resolve_category(category, priors)
    mesh_path = Path(mesh_path)
    path = None
    if out is not False:
        path = Path(out) if out is not None else mesh_path.with_name(mesh_path.stem + "_ingested.ply")
        path = check_output(path, [mesh_path], new_folder=True)
    cloud = load_cloud(mesh_path)
    mesh, repairs = _clean_mesh(cloud, str(mesh_path), non_manifold)
    for note in repairs:
        warnings.warn(f"{mesh_path}: {note}", UserWarning, stacklevel=2)
    vertices = np.asarray(mesh.vertices)
    length = principal_length(vertices)
    if not length > 0:
        raise PtoolError(f"{mesh_path}: all vertices coincide; the model has no size")
    unit, factor, size_scale = choose_scale(length, size_range)
    mesh.scale(factor * size_scale, center=np.zeros(3))
    points, normals, faces = resample(mesh, n_points, seed)
    segs = segment_cloud(points, normals, seed=seed, **(segment_kwargs or {}))
    best = segs[0]
    result_cloud = Cloud(points, normals, faces, best.labels)
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PtoolError(f"{path}: cannot create its folder ({exc.strerror})") from exc
        save_ply(Cloud(points, normals, faces, best.labels + 1), path)
    return IngestResult(path, result_cloud, name, unit, factor, size_scale,
                        principal_length(points), size_range, repairs, best.error)
