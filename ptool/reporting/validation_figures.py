"""Figures of the validation stage: Metric 1 of every method per task, with its spread over
folds."""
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
