"""Figures of the p-tools stage: fitted parts over their clouds, parameter distributions."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ptool.geometry.ptool import VECTOR_NAMES
from ptool.geometry.superquadric import superquadric_mesh
from ptool.reporting.style import (NEUTRAL_COLOUR, REFERENCE_COLOUR, SEGMENT_CMAP,
                                   THRESHOLD_COLOUR)

SEGMENT_COLOURS = plt.get_cmap(SEGMENT_CMAP).colors
KIND_ABBREVIATIONS = {"superquadric": "SQ", "superparaboloid": "SP"}


def fitted_parts_figure(clouds: dict, fits: dict, max_points: int = 1500, mesh_vertices: int = 400,
                        seed: int = 0) -> plt.Figure:
    """One 3-D panel per cloud: its points (by segment) and the meshes of the fitted parts.

    Parameters
    ----------
    clouds : dict name -> object with ``.points`` (n, 3) metres and ``.segments`` (n,) or None
    fits : dict name -> dict segment id -> `ptool.geometry.fitting.FitResult` (as `Extraction.fits`)
    max_points : points drawn per cloud (a seeded random subset)
    mesh_vertices : approximate vertices per fitted part mesh
    """
    rng = np.random.default_rng(seed)
    fig = plt.figure(figsize=(4.0 * len(clouds), 4.2))
    for i, (name, cloud) in enumerate(clouds.items()):
        ax = fig.add_subplot(1, len(clouds), i + 1, projection="3d")
        points = np.asarray(cloud.points)
        segments = np.zeros(len(points), int) if cloud.segments is None else np.asarray(cloud.segments)
        keep = rng.choice(len(points), size=min(max_points, len(points)), replace=False)
        ids = sorted(fits[name])
        colour = {s: SEGMENT_COLOURS[k % 10] for k, s in enumerate(ids)}
        ax.scatter(*points[keep].T, s=0.5, c=[colour.get(s, NEUTRAL_COLOUR) for s in segments[keep]])
        for segment in ids:
            fit = fits[name][segment]
            if fit.sq is None:
                continue
            vertices, faces = superquadric_mesh(fit.sq, mesh_vertices)
            ax.plot_trisurf(*vertices.T, triangles=faces, color=colour[segment], alpha=0.25,
                            linewidth=0)
        ax.set_box_aspect(np.ptp(points, axis=0) + 1e-9)
        ax.set_axis_off()
        errors = ", ".join(
            f"{KIND_ABBREVIATIONS[fits[name][s].sq.kind] if fits[name][s].sq else '-'} "
            f"{fits[name][s].error:.3g}" for s in ids)
        ax.set_title(f"{name}\nfit errors: {errors}", fontsize=7)
    fig.tight_layout()
    return fig


def parameter_histograms(ours: pd.DataFrame, authors: pd.DataFrame, bins: int = 30) -> plt.Figure:
    """Histograms (densities) of the 21 p-tool numbers: ours beside the authors'."""
    fig, axes = plt.subplots(3, 7, figsize=(17, 7))
    for ax, name in zip(axes.flat, VECTOR_NAMES):
        a, b = ours[name].to_numpy(float), authors[name].to_numpy(float)
        lo, hi = np.percentile(np.r_[a, b], [0.5, 99.5])
        edges = np.linspace(lo, hi if hi > lo else lo + 1e-6, bins + 1)
        ax.hist(np.clip(b, lo, hi), bins=edges, density=True, alpha=0.5, color=REFERENCE_COLOUR,
                label=f"authors ({len(b)})")
        ax.hist(np.clip(a, lo, hi), bins=edges, density=True, alpha=0.5, color=THRESHOLD_COLOUR,
                label=f"ours ({len(a)})")
        ax.set_title(name, fontsize=8)
        ax.tick_params(labelsize=6)
    axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    return fig
