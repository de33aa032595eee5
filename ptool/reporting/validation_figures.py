"""Figures of the validation stage: Metric 1 of every method per task, with its spread over
folds, and the margins of ours over the baselines with their intervals."""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

BARS = ("ours", "sim_thresholds", "scw", "constant", "random", "physics", "gp_toolweb")


def metric1_bars(summary: pd.DataFrame) -> plt.Figure:
    """Grouped bars: per task (and pooled) the fold-mean Metric 1 of each method, error bars
    one standard deviation over folds; ``summary`` is `ptool.evaluation.validation.summary`."""
    methods = [m for m in BARS if m in summary]
    x = np.arange(len(summary))
    width = 0.8 / len(methods)
    fig, ax = plt.subplots(figsize=(1.6 * len(summary) + 2, 3.6))
    for k, method in enumerate(methods):
        ax.bar(x + (k - (len(methods) - 1) / 2) * width, summary[method], width,
               yerr=summary.get(f"{method}_std"), label=method, capsize=2)
    ax.set_xticks(x, [t.replace("_", " ") for t in summary.index], fontsize=8)
    ax.set_ylabel("Metric 1 (mean over folds)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=7, ncol=len(methods), loc="lower center")
    fig.tight_layout()
    return fig


def margin_intervals_plot(margins: pd.DataFrame) -> plt.Figure:
    """Per task (and pooled) and baseline: the margin of ``ours`` over the baseline, a dot, and
    its bootstrap interval, a bar; ``margins`` is `ptool.evaluation.margins.margin_intervals`."""
    tasks = list(dict.fromkeys(margins["task"]))
    bases = list(dict.fromkeys(margins["baseline"]))
    fig, ax = plt.subplots(figsize=(6, 0.5 * len(tasks) + 1))
    for k, base in enumerate(bases):
        rows = margins[margins["baseline"] == base].set_index("task").loc[tasks]
        y = np.arange(len(tasks)) + (k - (len(bases) - 1) / 2) * 0.3
        ax.errorbar(rows["margin"], y, xerr=[rows["margin"] - rows["low"],
                                             rows["high"] - rows["margin"]],
                    fmt="o", capsize=3, label=f"ours - {base}")
    ax.axvline(0, color="grey", lw=0.8)
    ax.set_yticks(np.arange(len(tasks)), [t.replace("_", " ") for t in tasks], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel(f"margin in Metric 1 (mean over folds), {margins['level'].iloc[0]:.0%} interval "
                  "over categories", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
