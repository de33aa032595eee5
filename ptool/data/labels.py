"""Hand-labelled ratings of both datasets as one tidy table.

Upstream quirks fixed here: ToolWeb's files name tools with or without ``.ply`` and in mixed
case (normalised to the lower-case cloud name); ToolArtec's cutting file has a leading index
column and spells one tool ``ladle_artec_artec``; a tool listed twice for one task with
conflicting rows (ToolWeb hammering lists ``Tablefork_12_3dwh`` twice) is dropped as
ambiguous rather than guessed.
"""
from pathlib import Path

import pandas as pd

from ptool.errors import PtoolError
from ptool.tasks import TASKS
COLUMNS = ["dataset", "tool", "task", "rating", "mass_kg", "has_cloud", "source"]
RENAMES = {"ladle_artec_artec": "ladle_artec"}


def load_labels(raw_dir: str | Path) -> pd.DataFrame:
    """Every rating of both datasets: dataset, tool, task, rating (1-4), mass_kg, has_cloud,
    source.

    ``raw_dir`` is the datasets stage's output (``data/raw``). ``has_cloud``
    says whether the tool's point cloud is present there (the mirror lacks 28 ToolArtec scans).
    Extra ToolWeb labels in ``data/labels/toolweb_*.csv`` beside ``raw_dir`` are appended
    (see `read_extra_labels`); ``source`` says where each rating came from ("upstream" for the
    datasets' own files).
    """
    raw = Path(raw_dir)
    files = sorted(raw.glob("*/groundtruth_*.csv"))
    if not files:
        raise PtoolError(f"{raw}: no groundtruth_*.csv files; run the datasets stage first "
                         "(dvc repro datasets)")
    table = pd.concat([_read_label_file(f) for f in files], ignore_index=True)
    masses = toolweb_masses(table)
    ours = sorted((raw.parent / "labels").glob("toolweb_*.csv"))
    extra = [read_extra_labels(f, masses) for f in ours]
    table = pd.concat([table] + extra, ignore_index=True)
    key = ["dataset", "tool", "task"]
    table = table.drop_duplicates(subset=key + ["rating", "mass_kg"])  # agreeing: keep the first
    table = table[~table.duplicated(key, keep=False)]
    clouds = {(p.parent.name, p.stem.lower()) for p in raw.glob("*/*.ply")}
    table["has_cloud"] = [(d, t) in clouds for d, t in zip(table.dataset, table.tool)]
    table["rating"] = table["rating"].astype(int)
    return table[COLUMNS].sort_values(key).reset_index(drop=True)


def read_extra_labels(path: Path, masses: pd.Series) -> pd.DataFrame:
    """ToolWeb ratings from one of our label files: columns tool, task, rating and either
    mass_kg and source, or (hand labels) category and reason; a hand label's mass is the
    tool's mass in ToolWeb's own files (``masses``) and its source names the rubric line."""
    frame = pd.read_csv(path)
    if "mass_kg" not in frame:
        frame["mass_kg"] = frame["tool"].map(masses)
    if "source" not in frame:
        frame["source"] = "hand label (data/labels/README.md): " + frame["reason"]
    return frame[["tool", "task", "rating", "mass_kg", "source"]].assign(dataset="toolweb")


HAND_LABELS = "toolweb_rolling_cutting_hand.csv"
CATEGORY_SPELLING = {"fyingpan": "fryingpan"}   # one ToolWeb file name's typo


def category(tool: str) -> str:
    """A ToolWeb tool's category: its name's stem (``bottle_10_3dwh`` -> ``bottle``)."""
    stem = tool.split("_")[0].lower()
    return CATEGORY_SPELLING.get(stem, stem)


def toolweb_ratings(toolweb_dir: str | Path, labels_dir: str | Path) -> pd.DataFrame:
    """People's ratings of ToolWeb tools, read from ToolWeb's files alone: its own
    ``groundtruth_<task>.csv`` files and the hand labels (``HAND_LABELS`` in ``labels_dir``).
    Columns tool, task, rating, category; a tool listed twice with different ratings for a task
    is dropped as ambiguous."""
    files = sorted(Path(toolweb_dir).glob("groundtruth_*_*.csv"))
    if not files:
        raise PtoolError(f"{toolweb_dir}: no groundtruth_<task>.csv files; run the datasets "
                         "stage first (dvc repro datasets)")
    upstream = pd.concat([_read_label_file(f) for f in files], ignore_index=True)
    upstream = upstream.drop_duplicates(["tool", "task", "rating"])
    upstream = upstream[~upstream.duplicated(["tool", "task"], keep=False)]
    hand = pd.read_csv(Path(labels_dir) / HAND_LABELS)
    table = pd.concat([upstream, hand], ignore_index=True)[["tool", "task", "rating"]]
    return table.assign(category=table.tool.map(category)).reset_index(drop=True)


def toolweb_masses(labels: pd.DataFrame) -> pd.Series:
    """Mass (kg) of every ToolWeb tool in ToolWeb's own label files, indexed by tool name.

    ``labels`` is `load_labels`'s table (sorted by dataset, tool, task); the first task's
    mass is taken where a tool's files disagree.
    """
    upstream = labels[(labels.dataset == "toolweb") & (labels.source == "upstream")]
    return upstream.sort_values(["tool", "task"]).groupby("tool").mass_kg.first()


def _read_label_file(path: Path) -> pd.DataFrame:
    """One upstream ``groundtruth_<task>.csv``: rows of tool, mass (kg), rating[, extra]."""
    task = path.stem.removeprefix("groundtruth_")
    if task not in TASKS:
        raise PtoolError(f"{path}: unknown task '{task}'")
    frame = pd.read_csv(path, header=None)
    if pd.api.types.is_integer_dtype(frame[0]):
        frame = frame.iloc[:, 1:]  # a leading index column (ToolArtec cutting)
    frame = frame.iloc[:, :3]
    frame.columns = ["tool", "mass_kg", "rating"]
    tool = frame["tool"].str.strip().str.removesuffix(".ply").str.lower().replace(RENAMES)
    return pd.DataFrame({"dataset": path.parent.name, "tool": tool, "task": task,
                         "rating": frame["rating"], "mass_kg": frame["mass_kg"].astype(float),
                         "source": "upstream"})
