"""Automatic part segmentation of an unsegmented tool cloud, in the spirit of CPC.

The authors segment new clouds with CPC (Schoeler et al. 2015, "Constrained planar cuts"),
sweeping its parameters and keeping the segmentations whose free superquadric fit is good
(REFERENCE, "Learning and assessment"). This module is our own, much smaller, implementation
of the same idea, on numpy / scipy / scikit-learn:

1. **Downsample** to about ``max_points`` points: one representative point per voxel (not the
   voxel mean, so the two faces of a thin blade keep their opposite normals). Labels are
   mapped back to every input point by nearest neighbour at the end.
2. **Supervoxels**: k-means over ``[x, y, z, w n]`` (position plus normal, weighted by
   ``normal_weight`` times the seed resolution), started from one seed per voxel of a grid
   of ``seed_resolution`` (a fraction of the cloud's bounding-box diagonal). The normal term
   keeps the two sides of a thin part apart, as PCL's supervoxels do.
3. **Adjacency and convexity** (LCCP's rule): two supervoxels are adjacent when at least
   ``min_links`` k-nearest-neighbour links join them. With centroids ``c1, c2`` and mean
   normals ``n1, n2``, the edge is convex when ``(n1 - n2) . (c1 - c2) > 0`` or when the
   normals differ by less than ``concavity_tolerance_deg`` (gentle concavities, such as the
   inside of a spoon bowl, then count as convex).
4. **Merge (LCCP)** supervoxels along convex edges (connected components), then fold
   segments smaller than ``min_segment_frac`` of the points into the neighbour they share
   most links with.
5. **Constrained planar cuts (CPC)**: every concave edge proposes a local plane through the
   concave edges near it, normal to their mean direction; a plane's score is the concave
   share of the edges it crosses near it (Euclidean-connected to the proposing edge, each
   weighted by how squarely it crosses). The best non-overlapping planes (up to
   ``max_planes``) are applied alone, in pairs and all together; after a cut the supervoxels
   are merged along every edge not cut. This separates parts that a convex path around the
   concavity (or a noisy normal) would keep joined in LCCP.

`segment_cloud` sweeps seed resolution x concavity tolerance x {LCCP, CPC cut sets}, removes duplicate
segmentations, fits each segment with a free superquadric (`ptool.geometry.fitting.fit_superquadric`,
``kinds=("superquadric",)``) and keeps the segmentations whose mean fit distance is under a
threshold, relaxed step by step as in REFERENCE.

Our departure, written down: the authors' thresholds (0.0075 relaxed in 0.0025 steps up to
0.02) are on their fit error, whose scale the paper does not state and which is not the
project's `ptool.geometry.fitting.fit_error` (1.0 = perfect, growing as 1.5 per mm). We read them as
metres of **mean two-way surface distance** between each segment and its fitted superquadric
(points to surface and surface to points, averaged, each segment weighted by its share of
points), which is what a 7.5-20 mm scale suggests. Passing segmentations are ranked by that
error plus ``part_penalty_m`` per extra part (a mild preference for fewer, simpler parts,
without which the most fragmented segmentation always fits best).
"""
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ptool.errors import PtoolError

# Sweep (the CPC parameters the authors vary, in our terms).
SEED_RESOLUTIONS = (0.035, 0.06)         # fraction of the bounding-box diagonal
CONCAVITY_TOLERANCES_DEG = (10.0, 25.0)
THRESHOLDS_M = tuple(np.round(np.arange(0.0075, 0.02 + 1e-9, 0.0025), 4))
PART_PENALTY_M = 0.0002
MAX_POINTS = 3000
MIN_SEGMENT_FRAC = 0.03
NORMAL_WEIGHT = 1.0
KNN = 10
MIN_LINKS = 2
FIT_POINTS = 400
MAX_PLANES = 5
PLANARITY = 0.0                          # 0 disables the PCA cut planes (see candidate_cuts)


@dataclass(frozen=True, eq=False)
class Segmentation:
    """One segmentation of a cloud.

    Attributes
    ----------
    labels : (n,) int64, segment id per input point, 0..k-1, largest segment first
    params : dict, the sweep parameters that produced it
    error : float, metres; point-weighted mean two-way surface distance to each segment's
        free superquadric fit (inf when some segment could not be fitted)
    segment_errors : (k,) float64, metres, the same per segment
    threshold : float, metres; the threshold it passed (inf when nothing passed and this is
        the best-fitting fallback)
    """

    labels: np.ndarray
    params: dict
    error: float
    segment_errors: np.ndarray = field(default_factory=lambda: np.zeros(0))
    threshold: float = float("inf")

    @property
    def n_segments(self) -> int:
        return int(self.labels.max()) + 1 if len(self.labels) else 0


# ----------------------------------------------------------------------------- normals

def estimate_normals(points: np.ndarray, faces: np.ndarray | None = None, knn: int = 20) -> np.ndarray:
    """Unit normals (n, 3) for ``points``, pointing out of the tool.

    From the mesh ``faces`` (area-weighted vertex normals) when given, otherwise by PCA over
    ``knn`` neighbours, oriented consistently along a minimum spanning tree (Open3D). When
    Open3D cannot build that tree (Qhull fails on planar, collinear or cospherical clouds),
    `orient_away` orients each normal instead. Either way the whole field is flipped if most
    normals point towards the centroid.
    """
    import open3d as o3d

    points = np.asarray(points, dtype=np.float64)
    if faces is not None and len(faces):
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(points),
                                         o3d.utility.Vector3iVector(np.asarray(faces, dtype=np.int32)))
        mesh.compute_vertex_normals()
        normals = np.asarray(mesh.vertex_normals, dtype=np.float64).copy()
        bad = ~(np.linalg.norm(normals, axis=1) > 0.5)
        if bad.any():  # unreferenced vertices: take the nearest referenced one's normal
            good = np.flatnonzero(~bad)
            if len(good) == 0:
                return estimate_normals(points, None, knn)
            normals[bad] = normals[good[cKDTree(points[good]).query(points[bad])[1]]]
    else:
        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(min(knn, len(points) - 1)))
        oriented = False
        if len(points) > 3:
            try:
                pcd.orient_normals_consistent_tangent_plane(min(10, len(points) - 1))
                oriented = True
            except RuntimeError:  # Qhull's "initial Delaunay input sites are cocircular", ...
                pass
        normals = np.asarray(pcd.normals, dtype=np.float64).copy()
        if not oriented:
            normals = orient_away(points, normals)
    if np.sum(np.einsum("ij,ij->i", normals, points - points.mean(0)) < 0) > len(points) / 2:
        normals = -normals
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)


def orient_away(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Flip each of the (n, 3) ``normals`` to point away from the centroid of ``points``; a
    normal nearly square to that direction (everywhere on a flat sheet) is turned instead
    towards a viewpoint far out along the cloud's thinnest principal axis, as a one-sided scan
    sees it."""
    centred = points - points.mean(0)
    thinnest = np.linalg.svd(centred, full_matrices=False)[2][-1]
    radial = np.einsum("ij,ij->i", normals, centred)
    tangent = np.abs(radial) < 0.1 * np.linalg.norm(centred, axis=1)
    side = np.where(tangent, normals @ thinnest, radial)
    return np.where(side[:, None] < 0, -normals, normals)


# ----------------------------------------------------------------------------- stages

def voxel_downsample(points: np.ndarray, max_points: int) -> np.ndarray:
    """Indices of about ``max_points`` points, one per occupied voxel (deterministic)."""
    n = len(points)
    if n <= max_points:
        return np.arange(n)
    lo = points.min(0)
    diag = float(np.linalg.norm(points.max(0) - lo))
    size_lo, size_hi = diag * 1e-4, diag
    chosen = np.arange(n)
    for _ in range(25):  # bisect the voxel size for the largest count <= max_points
        size = np.sqrt(size_lo * size_hi)
        keys = np.floor((points - lo) / size).astype(np.int64)
        _, first = np.unique(keys, axis=0, return_index=True)
        if len(first) > max_points:
            size_lo = size
        else:
            size_hi = size
            chosen = np.sort(first)
            if len(first) > 0.9 * max_points:
                break
    return chosen


def supervoxels(points: np.ndarray, normals: np.ndarray, resolution: float,
                normal_weight: float = NORMAL_WEIGHT, seed: int = 0) -> np.ndarray:
    """Supervoxel id per point (k-means over position + weighted normal, grid-seeded)."""
    from sklearn.cluster import KMeans

    features = np.hstack([points, normal_weight * resolution * normals])
    keys = np.floor((points - points.min(0)) / resolution).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    k = int(inverse.max()) + 1
    if k < 2 or k >= len(points):
        return np.zeros(len(points), dtype=np.int64) if k < 2 else np.arange(len(points))
    init = np.zeros((k, features.shape[1]))
    np.add.at(init, inverse, features)
    init /= np.bincount(inverse, minlength=k)[:, None]
    km = KMeans(n_clusters=k, init=init, n_init=1, max_iter=10, random_state=seed)
    labels = km.fit_predict(features)
    _, labels = np.unique(labels, return_inverse=True)
    return labels.ravel().astype(np.int64)


@dataclass(frozen=True, eq=False)
class _Graph:
    centroids: np.ndarray   # (s, 3)
    normals: np.ndarray     # (s, 3)
    sizes: np.ndarray       # (s,)
    edges: np.ndarray       # (e, 2) supervoxel pairs, a < b
    links: np.ndarray       # (e,) number of point links
    angle: np.ndarray       # (e,) angle between the supervoxel normals, radians
    convex_rule: np.ndarray  # (e,) bool, LCCP's (n1 - n2) . (c1 - c2) > 0


def adjacency_graph(points: np.ndarray, normals: np.ndarray, sv: np.ndarray,
                    knn: int = KNN, min_links: int = MIN_LINKS) -> _Graph:
    """Supervoxel adjacency with LCCP convexity attributes."""
    s = int(sv.max()) + 1
    sizes = np.bincount(sv, minlength=s).astype(np.float64)
    centroids = np.zeros((s, 3))
    np.add.at(centroids, sv, points)
    centroids /= sizes[:, None]
    mean_n = np.zeros((s, 3))
    np.add.at(mean_n, sv, normals)
    mean_n /= np.maximum(np.linalg.norm(mean_n, axis=1, keepdims=True), 1e-12)
    k = min(knn + 1, len(points))
    dist, nbr = cKDTree(points).query(points, k)
    spacing = np.median(dist[:, 1]) if k > 1 else 0.0
    a = np.repeat(sv, k - 1)
    b = sv[nbr[:, 1:].ravel()]
    near = dist[:, 1:].ravel() < 4 * spacing + 1e-12
    keep = (a != b) & near
    a, b = np.minimum(a[keep], b[keep]), np.maximum(a[keep], b[keep])
    pairs, count = np.unique(np.column_stack([a, b]), axis=0, return_counts=True)
    pairs = pairs.reshape(-1, 2)
    strong = count >= min_links
    pairs, count = pairs[strong], count[strong]
    n1, n2 = mean_n[pairs[:, 0]], mean_n[pairs[:, 1]]
    d = centroids[pairs[:, 0]] - centroids[pairs[:, 1]]
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    angle = np.arccos(np.clip(np.einsum("ij,ij->i", n1, n2), -1, 1))
    rule = np.einsum("ij,ij->i", n1 - n2, d) > 0
    return _Graph(centroids, mean_n, sizes, pairs, count, angle, rule)


def _cluster_containing(points: np.ndarray, seed_index: int, link: float) -> np.ndarray:
    """Mask of the Euclidean cluster (single linkage at ``link``) that holds ``seed_index``."""
    pairs = cKDTree(points).query_pairs(link, output_type="ndarray")
    n = len(points)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)) \
        if len(pairs) else coo_matrix((n, n))
    _, comp = connected_components(graph, directed=False)
    return comp == comp[seed_index]


def candidate_cuts(g: _Graph, concave: np.ndarray, scale: float, max_planes: int = 6,
                   min_score: float = 0.3) -> list[np.ndarray]:
    """Edge masks of the best local planar cuts through the concave edges (CPC's idea).

    Every concave edge proposes planes through the concave edges near it (within
    ``2 scale``): one normal to their mean direction (the direction that crosses the
    concavity), and, when `PLANARITY` > 0, one fitted to their midpoints by PCA when they
    spread in a plane (smallest variance under `PLANARITY` times the middle one: a ring
    around a neck). The PCA planes are off by default: on ToolWeb (every other segmented
    cloud) they lowered the mean adjusted Rand index from 0.65 to 0.60. A plane cuts the edges whose supervoxels lie on opposite sides and whose
    midpoints are within ``scale`` of it and Euclidean-connected (links under ``2 scale``) to
    the proposing edge, so the cut stays local. Its score is the concave share of the cut,
    each edge weighted by how squarely it crosses the plane (CPC's directional weighting).
    Planes scoring over ``min_score`` are kept best first, skipping cuts that share more than
    half their edges with a better one.
    """
    seeds = np.flatnonzero(concave)
    if len(seeds) == 0:
        return []
    c0, c1 = g.centroids[g.edges[:, 0]], g.centroids[g.edges[:, 1]]
    mid = 0.5 * (c0 + c1)
    direction = c0 - c1
    direction /= np.maximum(np.linalg.norm(direction, axis=1, keepdims=True), 1e-12)
    tree = cKDTree(mid[seeds])
    proposals = []
    for e in seeds:
        near = seeds[tree.query_ball_point(mid[e], 2 * scale)]
        dirs = direction[near] * np.sign(direction[near] @ direction[e])[:, None]
        normal = dirs.mean(0)
        normal /= max(np.linalg.norm(normal), 1e-12)
        origin = mid[near].mean(0)
        normals = [normal]
        if len(near) >= 4:  # also a plane through the concave midpoints, when they spread as one
            spread, axes = np.linalg.eigh(np.cov((mid[near] - origin).T))
            if spread[0] < PLANARITY * spread[1]:
                normals.append(axes[:, 0])
        for normal in normals:
            side = (g.centroids - origin) @ normal
            crosses = (np.sign(side[g.edges[:, 0]]) != np.sign(side[g.edges[:, 1]])) & \
                (np.abs((mid - origin) @ normal) < scale)
            idx = np.flatnonzero(crosses)
            if e not in idx:
                idx = np.append(idx, e)
            local = idx[_cluster_containing(mid[idx], int(np.flatnonzero(idx == e)[0]), 2 * scale)]
            squareness = np.abs(direction[local] @ normal)
            score = float(np.sum(squareness * concave[local]) / max(np.sum(squareness), 1e-12))
            if score >= min_score and len(local) >= 3:
                proposals.append((score, local))
    proposals.sort(key=lambda item: -item[0])
    chosen: list[np.ndarray] = []
    for _, local in proposals:
        if any(len(np.intersect1d(local, other)) > 0.5 * min(len(local), len(other))
               for other in chosen):
            continue
        chosen.append(local)
        if len(chosen) == max_planes:
            break
    masks = []
    for local in chosen:
        mask = np.zeros(len(g.edges), dtype=bool)
        mask[local] = True
        masks.append(mask)
    return masks


def merge(g: _Graph, keep_edge: np.ndarray, min_size: float) -> np.ndarray:
    """Segment id per supervoxel: components over ``keep_edge``, small segments folded in."""
    s = len(g.sizes)
    e = g.edges[keep_edge]
    graph = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(s, s))
    _, seg = connected_components(graph, directed=False)
    while True:
        k = seg.max() + 1
        size = np.bincount(seg, weights=g.sizes, minlength=k)
        small = np.flatnonzero(size < min_size)
        if len(small) == 0 or k == 1:
            break
        a, b = seg[g.edges[:, 0]], seg[g.edges[:, 1]]
        between = a != b
        if not between.any():
            break
        # links between segments, both directions
        ab = np.concatenate([np.column_stack([a, b])[between], np.column_stack([b, a])[between]])
        w = np.concatenate([g.links[between], g.links[between]]).astype(np.float64)
        target = small[np.argmin(size[small])]
        rows = ab[:, 0] == target
        if not rows.any():
            size_order = np.argsort(size)
            # an isolated small segment: leave it (it is a separate piece of the cloud)
            isolated = [i for i in size_order if size[i] < min_size and not (ab[:, 0] == i).any()]
            if len(isolated) == len(small):
                break
            target = next(i for i in size_order if size[i] < min_size and (ab[:, 0] == i).any())
            rows = ab[:, 0] == target
        partners = np.bincount(ab[rows, 1], weights=w[rows], minlength=k)
        seg[seg == target] = int(np.argmax(partners))
        _, seg = np.unique(seg, return_inverse=True)
        seg = seg.ravel()
    return _relabel_by_size(seg, g.sizes)


def _relabel_by_size(labels: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Relabel 0..k-1, largest first (ties by first occurrence), so equal partitions compare equal."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    size = np.bincount(inverse, weights=weights)
    order = np.lexsort((first, -size))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[inverse].astype(np.int64)


def _canonical_key(labels: np.ndarray) -> bytes:
    """Key identical for equal partitions whatever the label names."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return rank[inverse.ravel()].astype(np.int32).tobytes()


def segment_candidates(points: np.ndarray, normals: np.ndarray, seed_resolution: float,
                       concavity_tolerances_deg=CONCAVITY_TOLERANCES_DEG,
                       max_planes: int = MAX_PLANES, min_segment_frac: float = MIN_SEGMENT_FRAC,
                       seed: int = 0) -> list[tuple[np.ndarray, dict]]:
    """Candidate segmentations (label per point, parameters) at one seed resolution.

    For each concavity tolerance: the LCCP segmentation (merge along convex edges) and the
    CPC-style ones (each single best planar cut, each pair of the best cuts and all of them
    together; then merge along every edge not cut).
    """
    diag = float(np.linalg.norm(points.max(0) - points.min(0)))
    resolution = seed_resolution * diag
    sv = supervoxels(points, normals, resolution, seed=seed)
    g = adjacency_graph(points, normals, sv)
    min_size = min_segment_frac * len(points)
    out = []
    if len(g.edges) == 0:
        return [(_relabel_by_size(sv), {"seed_resolution": float(seed_resolution)})]
    for tol in concavity_tolerances_deg:
        convex = g.convex_rule | (g.angle < np.radians(tol))
        base = {"seed_resolution": float(seed_resolution), "concavity_tolerance_deg": float(tol)}
        out.append((merge(g, convex, min_size)[sv], {**base, "method": "lccp"}))
        masks = candidate_cuts(g, ~convex, resolution, max_planes)
        subsets = [(i,) for i in range(len(masks))]
        subsets += [(i, j) for i in range(min(len(masks), 4)) for j in range(i + 1, min(len(masks), 4))]
        if len(masks) > 2:
            subsets.append(tuple(range(len(masks))))
        for subset in subsets:
            cut = np.logical_or.reduce([masks[i] for i in subset])
            out.append((merge(g, ~cut, min_size)[sv], {**base, "method": "cpc", "planes": list(subset)}))
    return out


# ----------------------------------------------------------------------------- scoring

def _segment_distance(points: np.ndarray, seed: int) -> float:
    """Mean two-way distance (m) between ``points`` and their free superquadric fit."""
    from ptool.geometry.fitting import fit_superquadric
    from ptool.geometry.superquadric import sample_superquadric

    if len(points) < 10:
        return float("inf")
    fit = fit_superquadric(points, kinds=("superquadric",), seed=seed, max_points=FIT_POINTS)
    if fit.sq is None:
        return float("inf")
    surface = sample_superquadric(fit.sq, max(4 * min(len(points), FIT_POINTS), 500), seed)
    if not np.isfinite(surface).all():
        return float("inf")
    to_surface = cKDTree(surface).query(points)[0]
    to_cloud = cKDTree(points).query(surface)[0]
    return float(0.5 * (to_surface.mean() + to_cloud.mean()))


def segment_distances(points: np.ndarray, labelings, seed: int = 0, executor=None) -> dict:
    """`score_segmentation`'s cache for ``labelings`` (each (n,) int): the fit distance (m) of
    every distinct segment, by its indices' bytes, computed largest first in ``executor``
    (a `concurrent.futures.Executor`; None: this process)."""
    indices = {}
    for labels in labelings:
        for i in range(int(labels.max()) + 1):
            idx = np.flatnonzero(labels == i)
            indices.setdefault(idx.tobytes(), idx)
    keys = sorted(indices, key=lambda k: -len(indices[k]))
    mapper = map if executor is None else executor.map
    return dict(zip(keys, mapper(_segment_distance, [points[indices[k]] for k in keys],
                                 [seed] * len(keys))))


def score_segmentation(points: np.ndarray, labels: np.ndarray, seed: int = 0,
                       cache: dict | None = None) -> tuple[float, np.ndarray]:
    """Point-weighted mean of the per-segment fit distances (m), and the per-segment values."""
    cache = {} if cache is None else cache
    k = int(labels.max()) + 1
    errors = np.zeros(k)
    for i in range(k):
        idx = np.flatnonzero(labels == i)
        key = idx.tobytes()
        if key not in cache:
            cache[key] = _segment_distance(points[idx], seed)
        errors[i] = cache[key]
    weights = np.bincount(labels, minlength=k) / len(labels)
    with np.errstate(invalid="ignore"):
        total = float(np.sum(weights * errors)) if np.isfinite(errors).all() else float("inf")
    return total, errors


# ----------------------------------------------------------------------------- sweep

def segment_cloud(points: np.ndarray, normals: np.ndarray | None = None, seed: int = 0, *,
                  seed_resolutions=SEED_RESOLUTIONS,
                  concavity_tolerances_deg=CONCAVITY_TOLERANCES_DEG, max_planes: int = MAX_PLANES,
                  thresholds_m=THRESHOLDS_M, part_penalty_m: float = PART_PENALTY_M,
                  max_points: int = MAX_POINTS, min_segment_frac: float = MIN_SEGMENT_FRAC,
                  max_segments: int = 8, fit: bool = True, executor=None) -> list[Segmentation]:
    """Segment a tool cloud into parts; the segmentations that pass the fit filter, best first.

    Parameters
    ----------
    points : (n, 3) float64, metres
    normals : (n, 3) float64 outward unit normals, or None to estimate them
        (`estimate_normals`; pass mesh-derived normals when the cloud has faces)
    seed : int, seeds supervoxel k-means, planar-cut RANSAC and fitting
    seed_resolutions, concavity_tolerances_deg, cuts : the parameter sweep (see module doc)
    thresholds_m : increasing fit-distance thresholds, metres; the first one that any
        segmentation passes decides the returned set
    part_penalty_m : added to the error per extra part when ranking
    max_points : the cloud is downsampled to about this many points before segmenting
    min_segment_frac : segments smaller than this share of the points are merged away
    max_segments : segmentations with more parts are discarded before fitting
    fit : False skips fitting (every segmentation returned, error nan, ranked by part count)
    executor : `concurrent.futures.Executor` or None, fits the segments in it (None: in this
        process; the supervoxels stay here: OpenMP's k-means can hang in a forked process);
        the result does not depend on it

    Returns
    -------
    list of `Segmentation`, best first (never empty: when nothing passes the last threshold,
    the single best-fitting segmentation is returned with ``threshold = inf``).
    """
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise PtoolError(f"segment_cloud: points must have shape (n, 3), got {points.shape}")
    if len(points) < 10:
        raise PtoolError(f"segment_cloud: {len(points)} points are too few to segment; "
                         "a tool cloud needs at least 10 (typically thousands)")
    if not np.isfinite(points).all():
        raise PtoolError("segment_cloud: points contain NaN or infinite values; drop them first")
    if normals is None:
        normals = estimate_normals(points)
    normals = np.asarray(normals, dtype=np.float64)
    if normals.shape != points.shape:
        raise PtoolError(f"segment_cloud: normals {normals.shape} do not match points {points.shape}")
    normals = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)

    keep = voxel_downsample(points, max_points)
    p, n = points[keep], normals[keep]
    back = cKDTree(p).query(points)[1]

    candidates: dict[bytes, tuple[np.ndarray, dict]] = {}
    for res in seed_resolutions:
        for labels, params in segment_candidates(p, n, res, concavity_tolerances_deg,
                                                 max_planes, min_segment_frac, seed):
            if labels.max() + 1 > max_segments:
                continue
            candidates.setdefault(_canonical_key(labels), (labels, params))
    if not candidates:  # every sweep point over-segmented: fall back to one part
        candidates[b""] = (np.zeros(len(p), dtype=np.int64), {"fallback": "single part"})

    cache = segment_distances(p, [c[0] for c in candidates.values()], seed, executor) if fit else {}
    scored = []
    for labels, params in candidates.values():
        if fit:
            error, per = score_segmentation(p, labels, seed, cache)
        else:
            error, per = float("nan"), np.full(labels.max() + 1, np.nan)
        scored.append((labels, params, error, per))

    def rank(item):
        labels, _, error, _ = item
        k = labels.max() + 1
        return (error + part_penalty_m * (k - 1)) if fit else k

    scored.sort(key=rank)

    def finish(item, threshold=float("inf")):
        labels, params, error, per = item
        full = labels[back]
        final = _relabel_by_size(full)
        order = np.empty(len(per), dtype=np.int64)
        order[final] = full  # order[new id] = old id
        return Segmentation(final, params, error, per[order], float(threshold))

    if not fit:
        return [finish(s) for s in scored]
    for threshold in thresholds_m:
        passed = [s for s in scored if s[2] <= threshold]
        if passed:
            return [finish(s, threshold) for s in passed]
    return [finish(min(scored, key=lambda s: s[2]))]
