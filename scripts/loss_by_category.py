"""Where Metric 1 is lost on ToolWeb's folds, per task and category (ToolWeb only, never a
test set; it reads the validate stage's ratings and chooses nothing).

Metric 1 is the mean over tools of ``1 - (rating - label)^2 / 9``, so a task's shortfall from 1
is the sum of its tools' ``(rating - label)^2 / 9`` over its number of tools. This splits that
sum by category, for the chain (``ours``), the constant and the physics alone (each held-out
tool's best simulated value over its own ToolWeb p-tools), and writes the categories of each
task, largest loss of ours first:

    python -m scripts.loss_by_category --ratings reports/validation/ratings.csv \\
        --out reports/validation/loss_by_category.csv
"""
import argparse
from pathlib import Path

import pandas as pd

METHODS = ("ours", "constant", "physics")


def category_losses(rows: pd.DataFrame) -> pd.DataFrame:
    """Per task and category of ``rows`` (the validate stage's ratings: task, category, truth
    and each of `METHODS`; an unrated tool counts as rated 1, as in the stage): its tools, their
    mean label and each method's mean rating and share of the task's Metric 1 shortfall (the
    shares of a task sum to 1 - its Metric 1 over all its held-out tools, to rounding)."""
    rows = rows.assign(**{m: rows[m].fillna(1) for m in METHODS})
    tools = rows.groupby("task").size()
    loss = {f"loss_{m}": (rows[m] - rows.truth) ** 2 / 9 / rows.task.map(tools) for m in METHODS}
    table = rows.assign(**loss).groupby(["task", "category"]).agg(
        tools=("truth", "size"), label=("truth", "mean"),
        **{f"rated_{m}": (m, "mean") for m in METHODS},
        **{f"loss_{m}": (f"loss_{m}", "sum") for m in METHODS})
    return table.round(4).sort_values(["task", "loss_ours"], ascending=[True, False])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ratings", type=Path, required=True, help="the validate stage's ratings.csv")
    parser.add_argument("--out", type=Path, required=True, help="the table (csv)")
    args = parser.parse_args()
    table = category_losses(pd.read_csv(args.ratings))
    table.to_csv(args.out)
    print(table.groupby("task").head(4).to_string())


if __name__ == "__main__":
    main()
