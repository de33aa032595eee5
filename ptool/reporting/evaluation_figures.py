"""Figures of the evaluation stage: the chosen parts of every test tool, confusion matrices."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ptool.reporting.style import PART_RGB, principal_view


def part_gallery(points: dict[str, np.ndarray], parts: dict[tuple[str, str], np.ndarray],
                 tasks: list[str]) -> plt.Figure:
    """Fig. 1-style thumbnails: one row per tool, one column per task; points coloured red
    (grasp), green (action) or grey (unused). ``parts[(tool, task)]`` holds 0/1/2 per point."""
    tools = list(points)
    fig, axes = plt.subplots(len(tools), len(tasks), figsize=(1.7 * len(tasks), 1.5 * len(tools)),
                             squeeze=False)
    for i, tool in enumerate(tools):
        xy = principal_view(points[tool])
        for j, task in enumerate(tasks):
            ax = axes[i, j]
            ax.set_axis_off()
            labels = parts.get((tool, task))
            if labels is None:
                continue
            ax.scatter(xy[:, 0], xy[:, 1], c=PART_RGB[labels], s=0.4, linewidths=0)
            ax.set_aspect("equal")
            if i == 0:
                ax.set_title(task.replace("_", " "), fontsize=8)
        axes[i, 0].text(-0.05, 0.5, tool, transform=axes[i, 0].transAxes, ha="right",
                        va="center", fontsize=7)
    fig.tight_layout()
    return fig


def confusion_plots(tables: dict[str, pd.DataFrame]) -> plt.Figure:
    """4 x 4 heatmaps of (true rating, predicted rating) counts, one per named table."""
    fig, axes = plt.subplots(1, len(tables), figsize=(2.8 * len(tables), 2.8), squeeze=False)
    for ax, (name, table) in zip(axes.flat, tables.items()):
        ax.imshow(table.to_numpy(), cmap="Blues")
        for (r, c), n in np.ndenumerate(table.to_numpy()):
            ax.text(c, r, str(n), ha="center", va="center", fontsize=8)
        ax.set_xticks(range(4), [1, 2, 3, 4])
        ax.set_yticks(range(4), [1, 2, 3, 4])
        ax.set_xlabel("predicted")
        ax.set_ylabel("label")
        ax.set_title(name, fontsize=9)
    fig.tight_layout()
    return fig
