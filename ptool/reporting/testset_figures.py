"""Figures of the test-sets stage: scans beside their simulated Kinect scans."""
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ptool.data.kinect import lay_on_table
from ptool.io import load_cloud


def plot_scan_vs_kinect(tools, artec_dir, kinect_dir, max_points: int = 4000, seed: int = 0,
                        titles=("Artec", "Kinect (sim.)")):
    """Figure: for each tool, its scan or mesh in ``artec_dir`` and its simulated Kinect scan,
    seen from above, the columns titled ``titles``.

    Both clouds are put flat in their principal frame (the Kinect scan is already in its
    table frame) and coloured by height.
    """
    rng = np.random.default_rng(seed)
    fig, axes = plt.subplots(len(tools), 2, figsize=(9, 2.2 * len(tools)), squeeze=False)
    for row, tool in zip(axes, tools):
        for col, (ax, folder, title) in enumerate(zip(row, (artec_dir, kinect_dir), titles)):
            cloud = load_cloud(Path(folder) / f"{tool}.ply")
            pts = cloud.points
            if col == 0:                      # the Kinect scan is in its table frame
                rot, shift = lay_on_table(pts)
                pts = pts @ rot.T + shift
            if len(pts) > max_points:
                pts = pts[rng.choice(len(pts), max_points, replace=False)]
            ax.scatter(pts[:, 0], pts[:, 1], c=pts[:, 2], s=0.5, cmap="viridis")
            ax.set_aspect("equal")
            ax.set_title(f"{tool} - {title} ({len(cloud)} points)", fontsize=8)
            ax.tick_params(labelsize=6)
    fig.tight_layout()
    return fig
