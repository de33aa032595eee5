"""Completing a one-sided scan's segments before they are fitted.

A depth camera sees a tool from one side only: a bottle or a rolling pin lying on a table
is scanned as a half-cylinder open underneath, which fits as a flat superquadric that rolls
about half as far as the whole one, and an open half-bottle scoops grains. A robot knows
where its camera was, so each segment that bulges towards the camera (convex, its normals
pointing away from its centroid) is completed by its mirror image through the plane across
the view at its silhouette: the median depth of the points seen edge-on (normal within
`EDGE_ON_COS` of perpendicular to the view), or its farthest points' depth when none are
(a flat blade seen face-on stays thin). A concave segment, such as a bowl's inside, is left
open: its far side is not the mirror of its near side.
"""
import numpy as np

from ptool.errors import PtoolError

EDGE_ON_COS = 0.3        # |normal . view| below this: the point is seen edge-on
MIN_EDGE_SHARE = 0.05    # ... a silhouette needs this share of the segment's points
FAR_QUANTILE = 0.02      # the farthest points' depth when there is no silhouette


def unit_view(view) -> np.ndarray:
    """The (3,) unit direction from the tool towards the camera; `PtoolError` if unusable."""
    view = np.asarray(view, dtype=np.float64)
    norm = np.linalg.norm(view) if view.shape == (3,) else 0.0
    if not np.isfinite(norm) or norm == 0:
        raise PtoolError(f"view {view.tolist()} is not a direction: give 3 finite numbers, "
                         "not all 0, pointing from the tool towards the camera")
    return view / norm


def is_convex(points: np.ndarray, normals: np.ndarray) -> bool:
    """Whether a segment's (m, 3) points bulge outwards: their (m, 3) normals point away
    from the centroid on average."""
    return float(np.mean(np.sum((points - points.mean(axis=0)) * normals, axis=1))) > 0


def silhouette_depth(points: np.ndarray, normals: np.ndarray, view: np.ndarray) -> float:
    """Depth along the unit ``view`` (m) of the plane a convex segment is mirrored through."""
    depth = points @ view
    edge_on = np.abs(normals @ view) < EDGE_ON_COS
    if edge_on.mean() >= MIN_EDGE_SHARE:
        return float(np.median(depth[edge_on]))
    return float(np.quantile(depth, FAR_QUANTILE))


def complete_segments(points: np.ndarray, normals: np.ndarray, labels: np.ndarray,
                      view) -> tuple[np.ndarray, np.ndarray]:
    """A one-sided scan's (n, 3) points and (n,) segment labels with every convex segment's
    mirror image appended (see the module docstring); (n, 3) ``normals`` oriented towards
    the camera, ``view`` (3,) from the tool towards it. Returns (n + k, 3) points and
    (n + k,) labels, the input first."""
    view = unit_view(view)
    extra_points, extra_labels = [points], [labels]
    for segment in np.unique(labels):
        mask = labels == segment
        seg_points, seg_normals = points[mask], normals[mask]
        if len(seg_points) < 3 or not is_convex(seg_points, seg_normals):
            continue
        height = seg_points @ view - silhouette_depth(seg_points, seg_normals, view)
        extra_points.append(seg_points - 2 * height[:, None] * view)
        extra_labels.append(labels[mask])
    return np.concatenate(extra_points), np.concatenate(extra_labels)
