"""Figures of the learning stage: calibration, rating histograms, input relevance."""
import matplotlib.pyplot as plt
import numpy as np

from ptool.geometry.ptool import VECTOR_NAMES
from ptool.reporting.style import THRESHOLD_COLOUR


def calibration_plot(cal, truth: np.ndarray, task: str,
                     xlabel: str = "best p-tool value (simulation units)") -> plt.Figure:
    """Each training tool's best value against its label, with the calibrated thresholds."""
    rng = np.random.default_rng(0)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.scatter(cal.best_values, truth + rng.uniform(-0.15, 0.15, len(truth)), s=12)
    for t in cal.thresholds:
        ax.axvline(t, color=THRESHOLD_COLOUR, lw=1)
    ax.set_yticks([1, 2, 3, 4])
    ax.set_xlabel(xlabel)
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
    relevance = 1.0 / np.exp(gp.theta_[1:-1])
    fig, ax = plt.subplots(figsize=(9, 3))
    ax.bar(range(len(relevance)), relevance)
    ax.set_xticks(range(len(relevance)), VECTOR_NAMES, rotation=70, fontsize=7)
    ax.set_ylabel("1 / length-scale")
    ax.set_title(f"{task}: which p-tool numbers matter", fontsize=9)
    fig.tight_layout()
    return fig
