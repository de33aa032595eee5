"""Tables I-III of the paper from per-tool predictions, with every baseline beside ours.

``predictions`` has one row per (dataset, tool, task) with the label ``truth`` and the
ratings 1-4 of each method in ``ours`` and ``scw``. The random baseline is computed on the
same labels; the constant baseline answers, per task, the rating chosen on ToolWeb.
"""
import numpy as np
import pandas as pd

from ptool.io import atomic_write, write_text
from ptool.learning.calibration import metric1, random_baseline
from ptool.tasks import PAPER_TASKS, REGISTRY

# Paper (IROS 2017) Tables I-III, as listed in REFERENCE.md (Table II from the task registry).
PAPER_TABLE1 = pd.DataFrame(
    {"ours": [0.89, 0.88, 0.84], "scw": [0.84, 0.85, 0.78], "random": [0.72, 0.79, 0.75],
     "random_std": [0.04, 0.05, 0.03], "random_p05": [0.77, 0.85, 0.80]},
    index=pd.Index(["toolartec", "smallartec", "toolkinect"], name="dataset"))
PAPER_TABLE2 = pd.DataFrame([vars(REGISTRY[t].paper) for t in PAPER_TASKS],
                            index=pd.Index(list(PAPER_TASKS), name="task"))
PAPER_TABLE3 = pd.DataFrame({"ours": [0.55, 0.56, 0.33, 0.52], "scw": [0.54, 0.27, 0.43, 0.23]},
                            index=pd.Index([1, 2, 3, 4], name="rating"))


def metric_row(rows: pd.DataFrame, draws: int, seed: int) -> dict:
    """Metric 1 of ours, ScW, constant and random ratings over ``rows``."""
    chance = random_baseline(rows["truth"].to_numpy(), draws=draws, seed=seed)
    return {"tools": len(rows),
            "ours": metric1(rows["ours"], rows["truth"]),
            "scw": metric1(rows["scw"], rows["truth"]),
            "constant": metric1(rows["constant"], rows["truth"]),
            "random": chance.mean, "random_std": chance.std, "random_p05": chance.p05}


def with_constant(predictions: pd.DataFrame, constant: dict[str, int]) -> pd.DataFrame:
    """Add the ``constant`` column: the per-task rating chosen on ToolWeb."""
    return predictions.assign(constant=predictions["task"].map(constant).astype(int))


def table1(predictions: pd.DataFrame, draws: int = 100_000, seed: int = 0) -> pd.DataFrame:
    """Metric 1 per dataset over the paper's four tasks, and over all five (``all_tasks``)."""
    rows = []
    for dataset, group in predictions.groupby("dataset", sort=False):
        paper = group[group.task.isin(PAPER_TASKS)]
        rows.append({"dataset": dataset, "tasks": "paper four"} | metric_row(paper, draws, seed))
        rows.append({"dataset": dataset, "tasks": "all five"} | metric_row(group, draws, seed))
    return pd.DataFrame(rows).set_index(["dataset", "tasks"])


def table2(predictions: pd.DataFrame, dataset: str = "toolartec", draws: int = 100_000,
           seed: int = 0) -> pd.DataFrame:
    """Metric 1 per task on one dataset (the paper's Table II is ToolArtec)."""
    group = predictions[predictions.dataset == dataset]
    rows = [{"task": task} | metric_row(rows, draws, seed)
            for task, rows in group.groupby("task", sort=False)]
    return pd.DataFrame(rows).set_index("task")


def rating_accuracy(rows: pd.DataFrame, methods) -> pd.DataFrame:
    """Per true rating 1-4 (``truth``), its tools and the share of them each of ``methods``
    rates exactly right (an unrated tool: rated 1; NaN for a rating no tool has)."""
    table = []
    for rating in (1, 2, 3, 4):
        sel = rows[rows.truth == rating]
        table.append({"rating": rating, "tools": len(sel),
                      **{m: float(np.mean(sel[m].fillna(1) == rating)) if len(sel) else np.nan
                         for m in methods}})
    return pd.DataFrame(table).set_index("rating")


def table3(predictions: pd.DataFrame, dataset: str = "toolartec") -> pd.DataFrame:
    """Accuracy per true rating (`rating_accuracy`) of ours, ScW and the constant on one test
    set, paper's four tasks."""
    group = predictions[(predictions.dataset == dataset) & predictions.task.isin(PAPER_TASKS)]
    return rating_accuracy(group, ("ours", "scw", "constant"))


def beside_paper(ours: pd.DataFrame, paper: pd.DataFrame) -> pd.DataFrame:
    """Our table with the paper's figures in ``paper_*`` columns (matched on the index; in
    Table I only beside the "paper four" rows, the tasks the paper's figures cover)."""
    flat = ours.reset_index()
    key = paper.index.name
    joined = flat.merge(paper.add_prefix("paper_"), left_on=key, right_index=True, how="left")
    if "tasks" in joined:
        joined.loc[joined["tasks"] != "paper four", [f"paper_{c}" for c in paper]] = np.nan
    return joined.set_index(ours.index.names)


def confusion(predictions: pd.DataFrame, method: str) -> pd.DataFrame:
    """Counts of (true rating, predicted rating) for ``method``: a 4 x 4 table."""
    table = pd.crosstab(predictions["truth"], predictions[method])
    return table.reindex(index=[1, 2, 3, 4], columns=[1, 2, 3, 4], fill_value=0)


def headline_metrics(t1: pd.DataFrame) -> dict[str, dict[str, float]]:
    """Per test set, Metric 1 of each method over the paper's four tasks (Table I's headline),
    rounded to 4 decimals: {dataset: {ours, scw, constant, random}}."""
    rows = t1.xs("paper four", level="tasks")
    return {dataset: {m: round(float(row[m]), 4) for m in ("ours", "scw", "constant", "random")}
            for dataset, row in rows.iterrows()}


def confusion_rows(predictions: pd.DataFrame, dataset: str = "toolartec") -> pd.DataFrame:
    """The (label, rating) pairs of every method on ``dataset``'s paper tasks: the data of the
    confusion matrices (one row per tool and task)."""
    rows = predictions[(predictions.dataset == dataset) & predictions.task.isin(PAPER_TASKS)]
    return rows[["tool", "task", "truth", "ours", "scw", "constant"]].reset_index(drop=True)


def save_tables(folder, tables: dict[str, pd.DataFrame], predictions: pd.DataFrame) -> None:
    """Write each table as ``<name>.csv`` (4 decimals) and ``<name>.md`` (3), and the
    predictions (without the points shown in figures) as ``predictions.csv``, each atomically,
    so a reader never sees a half-written table."""
    for name, table in tables.items():
        with atomic_write(folder / f"{name}.csv") as tmp:
            table.to_csv(tmp, float_format="%.4f")
        write_text(folder / f"{name}.md",
                   table.reset_index().to_markdown(index=False, floatfmt=".3f") + "\n")
    with atomic_write(folder / "predictions.csv") as tmp:
        predictions.drop(columns=["parts_shown"], errors="ignore").to_csv(
            tmp, index=False, float_format="%.6g")
