"""Figures of the augment stage: where the interpolated p-tools lie."""
import matplotlib.pyplot as plt
import pandas as pd

from ptool.reporting.style import SECOND_COLOUR, VALUE_COLOUR


def interpolation_scatter(ptools: pd.DataFrame, augmented: pd.DataFrame, pairs: list,
                          max_points: int = 20000, seed: int = 0) -> plt.Figure:
    """A few pairs of p-tool numbers (column names), ToolWeb p-tools over a seeded sample of
    at most ``max_points`` of their interpolations."""
    fig, axes = plt.subplots(1, len(pairs), figsize=(4 * len(pairs), 3.6))
    shown = augmented.sample(min(len(augmented), max_points), random_state=seed)
    for ax, (x, y) in zip(axes, pairs):
        ax.scatter(shown[x], shown[y], s=1, alpha=0.3, label="augmented", color=SECOND_COLOUR)
        ax.scatter(ptools[x], ptools[y], s=4, label="ToolWeb", color=VALUE_COLOUR)
        ax.set_xlabel(x)
        ax.set_ylabel(y)
    axes[0].legend(markerscale=4)
    fig.tight_layout()
    return fig
