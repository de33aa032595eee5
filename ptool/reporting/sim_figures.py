"""Figures of the simulate stage: how the world's values agree with people's ratings, the
distribution of simulated values, values against mass, and the best, a median and the worst
p-tool placed in the world."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ptool.geometry.ptool import VECTOR_NAMES
from ptool.reporting.scenes import render_scene_image
from ptool.reporting.style import SECOND_COLOUR, THRESHOLD_COLOUR, VALUE_COLOUR
from ptool.sim.fidelity import best_per_tool, fidelity


def fidelity_figure(values: pd.Series, tools: pd.Series, ratings: pd.DataFrame,
                    score_range: tuple, task: str) -> plt.Figure:
    """Each rated ToolWeb tool's best simulated value (x) against people's rating (y,
    jittered), and each category's mean value at its mean rating; the title gives the
    Spearman correlations and the shares of tools at the score's ceiling and floor.

    ``values`` and ``tools`` have one entry per p-tool (NaN = failed, counted as the floor);
    ``ratings`` one row per tool (tool, rating, category).
    """
    summary = fidelity(values.to_numpy(), tools.to_numpy(), ratings, score_range)
    best = best_per_tool(values.to_numpy(), tools.to_numpy(), score_range[0])
    rated = ratings.drop_duplicates("tool").set_index("tool")
    common = best.index.intersection(rated.index)
    jitter = np.random.default_rng(0).uniform(-0.12, 0.12, len(common))
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.scatter(best[common], rated.loc[common, "rating"] + jitter, s=10, color=VALUE_COLOUR,
               alpha=0.6, label="tool (best p-tool)")
    for name, cat in summary["categories"].items():
        ax.scatter(cat["value"], cat["rating"], s=30, marker="D", color=THRESHOLD_COLOUR)
        ax.annotate(name, (cat["value"], cat["rating"]), fontsize=6, xytext=(3, 3),
                    textcoords="offset points")
    ax.set_yticks([1, 2, 3, 4])
    ax.set_xlim(*score_range)
    ax.set_xlabel(f"{task}: best simulated value of the tool's p-tools")
    ax.set_ylabel("people's rating")
    ax.set_title(f"Spearman per tool {summary['spearman_per_tool']}, per category "
                 f"{summary['spearman_per_category']}; at ceiling {summary['at_ceiling']:.0%}, "
                 f"at floor {summary['at_floor']:.0%} ({summary['n_tools']} tools)", fontsize=8)
    fig.tight_layout()
    return fig


def value_histograms(sim: pd.DataFrame, trials: int, task: str) -> plt.Figure:
    """Values of the p-tools with a valid run (left) and the spread between their trials
    (right); ``sim`` holds ``value`` and ``value_0`` .. ``value_{trials-1}``."""
    vals = sim[[f"value_{t}" for t in range(trials)]].to_numpy()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    axes[0].hist(sim["value"].dropna(), bins=40, color=VALUE_COLOUR)
    axes[0].set_xlabel(f"{task} value (mean of valid runs)")
    axes[0].set_ylabel("p-tools")
    some = np.isfinite(vals).any(axis=1)  # (no warning for p-tools without a valid run)
    spread = np.nanmax(vals[some], axis=1) - np.nanmin(vals[some], axis=1)
    axes[1].hist(spread, bins=40, color=SECOND_COLOUR)
    axes[1].set_xlabel("max - min over trials")
    axes[1].set_ylabel("p-tools")
    fig.tight_layout()
    return fig


def value_against_mass(mass_kg: pd.Series, value: pd.Series, task: str) -> plt.Figure:
    """Each p-tool's value against its mass (kg)."""
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.scatter(mass_kg, value, s=6, alpha=0.5)
    ax.set_xlabel("p-tool mass (kg)")
    ax.set_ylabel(f"{task} value")
    fig.tight_layout()
    return fig


def scene_gallery(ptools: pd.DataFrame, value: pd.Series, task: str, n: int = 3):
    """The best, a median and the worst valid p-tool (the first ``n`` of those) placed in the
    world; None when no p-tool has a valid run."""
    valid = value.dropna().sort_values()
    if not len(valid):
        return None
    picks = {"best": valid.index[-1], "median": valid.index[len(valid) // 2], "worst": valid.index[0]}
    picks = dict(list(picks.items())[:n])
    fig, axes = plt.subplots(1, len(picks), figsize=(4.2 * len(picks), 3.4), squeeze=False)
    for ax, (what, idx) in zip(axes[0], picks.items()):
        row = ptools.loc[idx]
        render_scene_image(row[list(VECTOR_NAMES)].to_numpy(dtype=float), task, ax=ax,
                           grasp_kind=row["grasp_kind"], action_kind=row["action_kind"],
                           title=f"{what}: {row.get('cloud', idx)} ({valid[idx]:.4g})")
    fig.tight_layout()
    return fig
