"""Matplotlib figures shared by the notebooks (PNG output, deterministic for fixed inputs)."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .io import Cloud


def principal_view(points: np.ndarray) -> np.ndarray:
    """Project (n, 3) points onto their two main principal axes: (n, 2), long axis first."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    view = centred @ vt[:2].T
    signs = np.sign(np.sum(view ** 3, axis=0))  # fix each axis's sign by the skew of the data
    return view * np.where(signs == 0, 1, signs)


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
            ax.scatter(xy[:, 0], xy[:, 1], c="0.5", s=0.5, linewidths=0)
        else:
            ax.scatter(xy[:, 0], xy[:, 1], c=cloud.segments[keep] % 10, s=0.5, cmap="tab10",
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


def calibration_plot(cal, truth: np.ndarray, task: str) -> plt.Figure:
    """Each training tool's best value against its label, with the calibrated thresholds."""
    rng = np.random.default_rng(0)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.scatter(cal.best_values, truth + rng.uniform(-0.15, 0.15, len(truth)), s=12)
    for t in cal.thresholds:
        ax.axvline(t, color="tab:red", lw=1)
    ax.set_yticks([1, 2, 3, 4])
    ax.set_xlabel("best p-tool value (simulation units)")
    ax.set_ylabel("label")
    ax.set_title(f"{task}: thresholds {', '.join(f'{t:.4g}' for t in cal.thresholds)}; "
                 f"Metric 1 = {cal.metric1:.3f}", fontsize=9)
    fig.tight_layout()
    return fig


def rating_histograms(sets: dict[str, np.ndarray]) -> plt.Figure:
    """Side-by-side bars of rating counts (1-4) for each named set of ratings."""
    fig, ax = plt.subplots(figsize=(6, 3))
    width = 0.8 / len(sets)
    for k, (name, ratings) in enumerate(sets.items()):
        counts = np.bincount(np.asarray(ratings, dtype=int), minlength=5)[1:]
        ax.bar(np.arange(1, 5) + (k - (len(sets) - 1) / 2) * width, counts, width, label=name)
    ax.set_xticks([1, 2, 3, 4])
    ax.set_xlabel("rating")
    ax.set_ylabel("p-tools")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def relevance_plot(gp, task: str) -> plt.Figure:
    """Bar chart of 1 / ARD length-scale (standardised units) per p-tool number."""
    from .ptools import VECTOR_NAMES

    relevance = 1.0 / np.exp(gp.theta_[1:-1])
    fig, ax = plt.subplots(figsize=(9, 3))
    ax.bar(range(len(relevance)), relevance)
    ax.set_xticks(range(len(relevance)), VECTOR_NAMES, rotation=70, fontsize=7)
    ax.set_ylabel("1 / length-scale")
    ax.set_title(f"{task}: which p-tool numbers matter", fontsize=9)
    fig.tight_layout()
    return fig


PART_COLOURS = np.array([[0.67, 0.67, 0.67], [0.86, 0.12, 0.12], [0.12, 0.71, 0.12]])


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
            ax.scatter(xy[:, 0], xy[:, 1], c=PART_COLOURS[labels], s=0.4, linewidths=0)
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
