"""A simulated Kinect v2 scan of a tool mesh (the paper's ToolKinect set, which is not public).

The paper scanned 13 tools "with a Kinect v2 in an arc above a table" and removed the table
with RANSAC (REFERENCE). `simulate_kinect_scan` reproduces that acquisition on a mesh:

- **Scene**: the tool lies on a table (plane z = 0) in its most stable-looking pose: the
  principal axis of least spread vertical, the longest along x, resting on its lowest point.
  The table is a square slab reaching 5 cm beyond the tool, so it is seen and must be removed as on a real
  scan.
- **Camera**: Kinect v2 depth camera, 512 x 424 pixels, 70.6 x 60 degrees field of view
  (fx = 362, fy = 367 px), range 0.5-4.5 m. ``n_views`` poses on an arc of radius
  ``distance_m`` (default 0.8 m) centred on the tool, in the vertical plane across its long
  axis, from ``-arc_deg/2`` to ``+arc_deg/2`` about the vertical (default +-50 degrees), each
  looking at the tool. Depth is raycast with Open3D (``RaycastingScene``) at that
  resolution, so parts narrower than a pixel's footprint (about 2.2 mm at 0.8 m) are hit by
  few or no rays, and the underside (facing the table) is never seen.
- **Depth noise** (our model): Gaussian along each ray, sigma(z) = 1.5 mm + 2.5e-3 m^-1 z^2
  (z in m: 3.1 mm at 0.8 m), times 1 / cos(incidence) up to 2x at grazing angles; pixels with
  incidence beyond ``max_incidence_deg`` (80) return nothing. Published Kinect v2
  characterisations (time of flight) report axial noise of about 1-2 mm at 1 m growing roughly
  quadratically with distance and sharply at grazing incidence; the paper itself says only
  that the Kinect scans are noisier and lose thin parts, which this model gives.
- **Flying-pixel filter**: time-of-flight pixels straddling a depth discontinuity return
  mixed depths; like the Kinect drivers, pixels whose depth differs from a 4-neighbour by more
  than ``edge_jump_m`` (default 1 cm) are dropped. This also erodes thin parts by a pixel
  on each side, which is how a real Kinect loses chopsticks and blade edges.
- **Fusion and table removal**: the views' points (world frame) are cropped to the table,
  fused, voxel-downsampled (``voxel_m``, default 2 mm, which also averages the noise of
  overlapping views), the table plane is found by RANSAC (`table_plane`: seeded, numpy; Open3D's
  ``segment_plane`` gave different planes on two runs with the same seed) and everything
  within ``table_margin_m`` (6 mm, about twice the noise) of it or below it is dropped; small clusters left over (table
  fragments) are removed by DBSCAN, keeping clusters with at least 20 % of the largest's points, and isolated noise points by
  Open3D's statistical outlier removal (20 neighbours, 2 standard deviations).
  Normals are estimated (PCA, 20 neighbours) and oriented towards the camera(s) that saw
  each point (the fused, voxel-averaged direction of the raycast hits' camera-facing normals).

Deterministic for a seed (numpy noise and RANSAC).
"""
import numpy as np

from ptool.errors import PtoolError
from ptool.io import Cloud

WIDTH_PX, HEIGHT_PX = 512, 424
FOV_DEG = (70.6, 60.0)
RANGE_M = (0.5, 4.5)
NOISE_BASE_M = 1.5e-3
NOISE_QUAD_PER_M = 2.5e-3
MAX_INCIDENCE_GAIN = 2.0
KEEP_CLUSTER_FRAC = 0.2


def intrinsics(width: int = WIDTH_PX, height: int = HEIGHT_PX, fov_deg=FOV_DEG) -> np.ndarray:
    """3x3 pinhole intrinsic matrix for the given image size and (horizontal, vertical) FOV."""
    fx = 0.5 * width / np.tan(np.radians(fov_deg[0]) / 2)
    fy = 0.5 * height / np.tan(np.radians(fov_deg[1]) / 2)
    return np.array([[fx, 0, width / 2], [0, fy, height / 2], [0, 0, 1.0]])


def depth_sigma(z: np.ndarray) -> np.ndarray:
    """Axial depth noise sigma (m) at depth ``z`` (m) for frontal incidence."""
    return NOISE_BASE_M + NOISE_QUAD_PER_M * np.asarray(z) ** 2


def lay_on_table(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R and translation t putting ``points`` flat on the table z = 0.

    Least-spread principal axis vertical, largest along x; lowest point at z = 0, the
    footprint centred on the origin. World points are ``points @ R.T + t``.
    """
    centred = points - points.mean(0)
    _, _, axes = np.linalg.svd(centred, full_matrices=False)   # rows: most to least spread
    rot = np.array([axes[0], axes[1], axes[2]])
    if np.linalg.det(rot) < 0:
        rot[1] = -rot[1]
    local = centred @ rot.T
    # rest on the flatter side: put the heavier half of the thin axis down
    if np.sum(local[:, 2] > 0) > np.sum(local[:, 2] < 0):
        rot[1:] = -rot[1:]
        local = centred @ rot.T
    lo, hi = local.min(0), local.max(0)
    shift = -np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
    return rot, shift - points.mean(0) @ rot.T


def camera_poses(center: np.ndarray, n_views: int, distance_m: float, arc_deg: float):
    """Eyes (n, 3) and world-to-camera rotations (n, 3, 3) on an arc above ``center``."""
    angles = np.radians(np.linspace(-arc_deg / 2, arc_deg / 2, n_views)) if n_views > 1 \
        else np.zeros(1)
    eyes, rots = [], []
    for a in angles:
        eye = center + distance_m * np.array([0.0, np.sin(a), np.cos(a)])
        forward = center - eye
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, [1.0, 0.0, 0.0])   # image rows run along the tool's axis
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        eyes.append(eye)
        rots.append(np.vstack([right, down, forward]))   # camera x right, y down, z forward
    return np.array(eyes), np.array(rots)


def _render(scene, eye, rot, K, width, height):
    """Depth image (h, w) in m (inf = no return), hit normals (h, w, 3), ray dirs (h, w, 3)."""
    import open3d as o3d

    u, v = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    cam = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones_like(u)], -1)
    dirs = cam @ rot                       # world directions with unit forward component
    rays = np.concatenate([np.broadcast_to(eye, dirs.shape), dirs], -1).astype(np.float32)
    hit = scene.cast_rays(o3d.core.Tensor(rays))
    depth = hit["t_hit"].numpy().astype(np.float64)        # = z in the camera frame
    normals = hit["primitive_normals"].numpy().astype(np.float64)
    return depth, normals, dirs


def table_plane(points: np.ndarray, threshold_m: float, rng: np.random.Generator,
                iterations: int = 500) -> np.ndarray:
    """RANSAC plane (a, b, c, d), unit normal, of the most points (n, 3; m) within
    ``threshold_m``: ``iterations`` seeded triples, the best refitted to its inliers by SVD."""
    tri = points[rng.integers(0, len(points), (iterations, 3))]                # (k, 3, 3)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(normals, axis=1)
    ok = norm > 1e-12
    if not ok.any():
        raise PtoolError("the simulated scan's points are collinear; no table plane to remove")
    normals = normals[ok] / norm[ok, None]
    offsets = -np.einsum("ij,ij->i", normals, tri[ok, 0])
    counts = [int(np.sum(np.abs(points @ n + d) <= threshold_m)) for n, d in zip(normals, offsets)]
    best = int(np.argmax(counts))
    inliers = points[np.abs(points @ normals[best] + offsets[best]) <= threshold_m]
    centre = inliers.mean(axis=0)
    normal = np.linalg.svd(inliers - centre, full_matrices=False)[2][2]
    return np.r_[normal, -normal @ centre]


def simulate_kinect_scan(mesh_or_cloud, seed: int = 0, n_views: int = 7, distance_m: float = 0.8,
                         arc_deg: float = 100.0, voxel_m: float = 0.002,
                         max_incidence_deg: float = 80.0, edge_jump_m: float = 0.01,
                         table_margin_m: float = 0.006, width: int = WIDTH_PX,
                         height: int = HEIGHT_PX) -> Cloud:
    """Simulated Kinect v2 scan of a tool mesh lying on a table (see module doc).

    Parameters
    ----------
    mesh_or_cloud : `Cloud` with faces, or an ``open3d.geometry.TriangleMesh``; metres
    seed : int, seeds depth noise and RANSAC
    n_views : camera poses on the arc
    distance_m : camera distance to the tool centre
    arc_deg : angular span of the arc about the vertical
    voxel_m : voxel size for fusing the views
    max_incidence_deg : rays meeting the surface more obliquely return nothing
    edge_jump_m : flying-pixel filter threshold (None or 0 disables it)
    table_margin_m : points within this height of the RANSAC table plane are dropped

    Returns
    -------
    Cloud with points (n, 3) in metres in the table frame (table z = 0, tool long axis along
    x) and normals (n, 3) oriented towards the cameras; no faces, no segments.
    """
    import open3d as o3d

    if isinstance(mesh_or_cloud, Cloud):
        if mesh_or_cloud.faces is None or len(mesh_or_cloud.faces) == 0:
            raise PtoolError("simulate_kinect_scan needs a mesh (a Cloud with faces); "
                             "re-mesh the cloud first, e.g. with ptool.data.ingest")
        vertices = np.asarray(mesh_or_cloud.points, dtype=np.float64)
        faces = np.asarray(mesh_or_cloud.faces, dtype=np.int64)
    else:
        vertices = np.asarray(mesh_or_cloud.vertices, dtype=np.float64)
        faces = np.asarray(mesh_or_cloud.triangles, dtype=np.int64)
        if len(faces) == 0:
            raise PtoolError("simulate_kinect_scan: the mesh has no triangles")
    if n_views < 1:
        raise PtoolError(f"n_views must be at least 1, got {n_views}")
    if not RANGE_M[0] <= distance_m <= RANGE_M[1]:
        raise PtoolError(f"distance_m = {distance_m} is outside the Kinect v2 range "
                         f"{RANGE_M[0]}-{RANGE_M[1]} m")
    rng = np.random.default_rng(seed)

    rot, shift = lay_on_table(vertices)
    world = vertices @ rot.T + shift
    world[:, 2] += 1e-4                                   # just above the table surface
    lo, hi = world.min(0), world.max(0)
    half = 0.5 * max(hi[0] - lo[0], hi[1] - lo[1]) + 0.05
    table = o3d.geometry.TriangleMesh.create_box(2 * half, 2 * half, 0.02)
    table.translate((-half, -half, -0.02))

    scene = o3d.t.geometry.RaycastingScene()
    tool_mesh = o3d.t.geometry.TriangleMesh()
    tool_mesh.vertex.positions = o3d.core.Tensor(world.astype(np.float32))
    tool_mesh.triangle.indices = o3d.core.Tensor(faces.astype(np.int32))
    scene.add_triangles(tool_mesh)
    scene.add_triangles(o3d.t.geometry.TriangleMesh.from_legacy(table))

    K = intrinsics(width, height)
    center = np.array([0.0, 0.0, 0.5 * (hi[2] - lo[2])])
    eyes, rots = camera_poses(center, n_views, distance_m, arc_deg)
    cos_max = np.cos(np.radians(max_incidence_deg))
    clouds, sides = [], []
    for eye, r in zip(eyes, rots):
        depth, normals, dirs = _render(scene, eye, r, K, width, height)
        valid = np.isfinite(depth) & (depth >= RANGE_M[0]) & (depth <= RANGE_M[1])
        unit = dirs / np.linalg.norm(dirs, axis=-1, keepdims=True)
        cos_inc = np.abs(np.einsum("hwk,hwk->hw", unit, normals))
        valid &= cos_inc > cos_max
        noisy = depth + rng.standard_normal(depth.shape) * depth_sigma(np.where(valid, depth, 0)) \
            / np.clip(cos_inc, 1 / MAX_INCIDENCE_GAIN, 1)
        if edge_jump_m:
            d = np.where(valid, noisy, np.inf)
            jump = np.zeros_like(valid)
            for axis in (0, 1):
                with np.errstate(invalid="ignore"):
                    diff = np.abs(np.diff(d, axis=axis))
                    big = ~(diff <= edge_jump_m)              # inf - inf (both empty) is nan: also big
                both_empty = ~(np.isfinite(np.delete(d, -1, axis)) | np.isfinite(np.delete(d, 0, axis)))
                big &= ~both_empty
                pad = [(0, 0), (0, 0)]
                pad[axis] = (0, 1)
                jump |= np.pad(big, pad)
                pad[axis] = (1, 0)
                jump |= np.pad(big, pad)
            valid &= ~jump
        pts = eye + dirs[valid] * noisy[valid][:, None]
        facing = normals[valid] * -np.sign(np.einsum("ij,ij->i", normals[valid], dirs[valid]))[:, None]
        clouds.append(pts)
        sides.append(facing)                              # orientation reference: towards this camera
    pts, ref = np.vstack(clouds), np.vstack(sides)
    inside = (np.abs(pts[:, 0]) < half) & (np.abs(pts[:, 1]) < half) & (pts[:, 2] > -0.05)
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts[inside]))
    pcd.normals = o3d.utility.Vector3dVector(ref[inside])
    pcd = pcd.voxel_down_sample(voxel_m)
    if len(pcd.points) < 10:
        raise PtoolError("the simulated scan saw almost nothing; check the mesh is in metres")
    fused = np.asarray(pcd.points)
    a, b, c, d = table_plane(fused, table_margin_m, rng)
    if c < 0:
        a, b, c, d = -a, -b, -c, -d
    height_above = (fused @ np.array([a, b, c]) + d) / np.linalg.norm([a, b, c])
    above = height_above > table_margin_m
    tool, ref = fused[above], np.asarray(pcd.normals)[above]
    if len(tool) < 10:
        raise PtoolError("the simulated scan kept no points above the table; the tool is "
                         "thinner than the table margin or too small for the Kinect")
    tpcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(tool))
    labels = np.asarray(tpcd.cluster_dbscan(eps=4 * voxel_m, min_points=3))
    if (labels >= 0).any():
        counts = np.bincount(labels[labels >= 0])
        keep = np.isin(labels, np.flatnonzero(counts >= KEEP_CLUSTER_FRAC * counts.max()))
        tool, ref = tool[keep], ref[keep]
        tpcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(tool))
    _, kept = tpcd.remove_statistical_outlier(nb_neighbors=20, std_ratio=2.0)
    tpcd = tpcd.select_by_index(kept)
    ref = ref[np.asarray(kept, dtype=np.int64)]
    tpcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
    normals = np.asarray(tpcd.normals, dtype=np.float64).copy()
    normals[np.einsum("ij,ij->i", normals, ref) < 0] *= -1
    return Cloud(np.asarray(tpcd.points, dtype=np.float64), normals)
