"""Figures of the datasets stage: cloud galleries and label histograms (PNG output,
deterministic for fixed inputs)."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ptool.io import Cloud
from ptool.reporting.style import NEUTRAL_COLOUR, SEGMENT_CMAP, principal_view


def cloud_gallery(clouds: dict[str, Cloud], ncols: int = 10, max_points: int = 1500,
                  seed: int = 0) -> plt.Figure:
    """A grid of thumbnails, one per cloud, points coloured by segment (grey when none)."""
    rng = np.random.default_rng(seed)
    nrows = max(1, -(-len(clouds) // ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(1.6 * ncols, 1.6 * nrows), squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, (name, cloud) in zip(axes.flat, clouds.items()):
        keep = rng.choice(len(cloud), size=min(max_points, len(cloud)), replace=False)
        xy = principal_view(cloud.points[keep])
        if cloud.segments is None:
            ax.scatter(xy[:, 0], xy[:, 1], c=NEUTRAL_COLOUR, s=0.5, linewidths=0)
        else:
            ax.scatter(xy[:, 0], xy[:, 1], c=cloud.segments[keep] % 10, s=0.5, cmap=SEGMENT_CMAP,
                       vmin=0, vmax=9, linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(name, fontsize=6)
    fig.tight_layout()
    return fig


def label_histograms(labels: pd.DataFrame) -> plt.Figure:
    """Bar charts of rating counts (1-4), one panel per task, one bar group per dataset."""
    tasks = list(dict.fromkeys(labels["task"]))
    datasets = list(dict.fromkeys(labels["dataset"]))
    fig, axes = plt.subplots(1, len(tasks), figsize=(3 * len(tasks), 2.6), sharey=True,
                             squeeze=False)
    width = 0.8 / len(datasets)
    for ax, task in zip(axes.flat, tasks):
        for k, dataset in enumerate(datasets):
            counts = (labels[(labels.task == task) & (labels.dataset == dataset)]["rating"]
                      .value_counts().reindex([1, 2, 3, 4], fill_value=0))
            ax.bar(np.arange(1, 5) + (k - (len(datasets) - 1) / 2) * width, counts.values,
                   width=width, label=dataset)
        ax.set_title(task, fontsize=9)
        ax.set_xticks([1, 2, 3, 4])
        ax.set_xlabel("rating")
    axes.flat[0].set_ylabel("tools")
    axes.flat[-1].legend(fontsize=7)
    fig.tight_layout()
    return fig
