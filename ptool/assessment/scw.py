"""The ScW baseline (Schoeler & Wörgötter 2016), re-implemented from REFERENCE.md.

Each segment of a tool gets a shape signature: a 2-D histogram, over pairs of its points, of
the signed angle between their normals (positive where the pair is convex, negative where
concave) against their distance normalised by the segment's largest extent (20 x 20 bins).
A tool is described by the signatures of two of its segments, taken in both orders. Per task,
a one-class SVM learns the descriptors of ideal tools (rated 4 on ToolWeb); a new tool's
score is the SVM decision value of its most ideal-looking segment pair, and thresholds fitted
on ToolWeb turn scores into ratings 1-4. Like the original it ignores mass and absolute size.
"""
from dataclasses import dataclass

import numpy as np
from sklearn.svm import OneClassSVM

from ptool.assessment.candidates import clean_points
from ptool.errors import PtoolError

BINS = 20


def estimate_normals(points: np.ndarray, k: int = 20) -> np.ndarray:
    """Unit normals (n, 3) from k-nearest-neighbour planes (Open3D), oriented away from the
    centroid."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(k))
    normals = np.asarray(pcd.normals)
    outward = np.sign(np.einsum("ij,ij->i", normals, points - points.mean(axis=0)))
    return normals * np.where(outward == 0, 1, outward)[:, None]


def part_signature(points: np.ndarray, normals: np.ndarray, pairs: int = 4000,
                   seed: int = 0) -> np.ndarray:
    """The (BINS * BINS,) signature of one segment: a normalised histogram of point pairs.

    Parameters
    ----------
    points, normals : (n, 3) arrays, metres and unit vectors
    pairs : number of random point pairs sampled
    """
    if len(points) < 3:
        raise PtoolError(f"a segment needs at least 3 points for a signature, got {len(points)}")
    rng = np.random.default_rng(seed)
    i, j = rng.integers(0, len(points), size=(2, pairs))
    offset = points[i] - points[j]
    distance = np.linalg.norm(offset, axis=1)
    extent = distance.max()
    cos = np.clip(np.einsum("ij,ij->i", normals[i], normals[j]), -1.0, 1.0)
    convex = np.einsum("ij,ij->i", normals[i] - normals[j], offset) >= 0
    angle = np.where(convex, 1.0, -1.0) * np.arccos(cos)
    hist, _, _ = np.histogram2d(angle, distance / (extent if extent > 0 else 1.0), bins=BINS,
                                range=[[-np.pi, np.pi], [0.0, 1.0]])
    return (hist / hist.sum()).ravel()


def tool_descriptors(points: np.ndarray, segments: np.ndarray, normals: np.ndarray | None = None,
                     seed: int = 0) -> np.ndarray:
    """Descriptors (m, 2 * BINS * BINS) of every ordered pair of distinct segments.

    A one-segment tool pairs its segment with itself.
    """
    normals = estimate_normals(points) if normals is None else normals
    ids = [s for s in np.unique(segments) if (segments == s).sum() >= 3]
    if not ids:
        raise PtoolError("no segment has at least 3 points")
    sig = {s: part_signature(points[segments == s], normals[segments == s], seed=seed)
           for s in ids}
    pairs = [(a, b) for a in ids for b in ids if a != b] or [(ids[0], ids[0])]
    return np.array([np.concatenate([sig[a], sig[b]]) for a, b in pairs])


@dataclass
class ScW:
    """A per-task ScW model: a one-class SVM over ideal tools' descriptors."""

    nu: float = 0.2
    gamma: str | float = "scale"

    def fit(self, ideal_descriptors: list[np.ndarray]) -> "ScW":
        """Learn the ideal from a list of per-tool descriptor arrays (m_i, d)."""
        self.svm_ = OneClassSVM(nu=self.nu, gamma=self.gamma).fit(np.vstack(ideal_descriptors))
        return self

    def score(self, descriptors: np.ndarray) -> float:
        """Closeness of a tool to the learned ideal: its best pair's SVM decision value."""
        return float(self.svm_.decision_function(descriptors).max())


def scw_descriptors(cloud, segments, seed: int = 0, name: str = "cloud") -> np.ndarray:
    """ScW descriptors of a cloud from point labels ``segments`` (n_points,): its given segments,
    or the automatic segmentation its candidates were extracted from (`Candidates.labelings`)."""
    if segments is None:
        raise PtoolError(f"{name}: ScW needs the cloud's segments (point labels); it has none")
    points, _ = clean_points(cloud.points, name)
    return tool_descriptors(points, np.asarray(segments), normals=cloud.normals, seed=seed)
