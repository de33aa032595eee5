"""Cross-validation on ToolWeb: the development loop, on the training data only.

ToolWeb's labelled tools are split into K folds grouped by category (every bottle in one fold).
In each fold, everything that learns sees the training folds alone: the task function (the
training tools' own p-tools and the augmented p-tools both of whose parents come from training
tools, as the learning stage simulated them), its thresholds (each training tool's chosen value
from its automatic candidates against its label, as the learning stage calibrates them), the
constant rating and ScW (the authors' segments of the training tools; a cloud without them:
its automatic segmentation). The fold's task function follows the learning stage's recipe
(`training_rows`) over every cloud outside the held-out categories, the ones without the
task's label included (10 for hammering), as the shipped model learns from them. A held-out
tool is then rated as a test scan is: from its cloud alone (automatic segmentation and
candidates, its given segments ignored, `ptool.evaluation.scans`) and its mass, and again
from a simulated Kinect scan of its mesh (`ptool.data.toolweb_kinect`), so the loop sees the
gap between web models and scans.

Besides Metric 1 of every method, a signal budget says where a loss happens, each against the
labels: (a) ``physics``: the tool's best simulated value over its own ToolWeb p-tools, through
thresholds calibrated on the training tools' best simulated values (what the worlds know);
(b) ``gp_toolweb``: the task function's best over the same p-tools, same thresholds (what the
learning keeps); (c) ``ours``: its best over the automatic candidates (the whole chain).
``sim_thresholds`` rates the chain's chosen value by the simulation-calibrated thresholds, as
the chain did before its thresholds were calibrated on its own output. Every training value
comes from the simulate and learning stages' runs; the only simulations run here are the
chain's checks of the best-ranked candidates, as an assessment runs them.
"""
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from ptool.assessment.choice import chosen_values
from ptool.data.labels import category
from ptool.errors import PtoolError
from ptool.evaluation.rating import constant_ratings, train_scw
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.learning.calibration import (calibrate_thresholds, metric1, random_baseline,
                                        ratings_from_thresholds)
from ptool.learning.gp import TaskFunction
from ptool.learning.stage import (KINDS, chain_calibration, ptool_keys, score_range,
                                  training_rows, training_values)

METHODS = ("ours", "scw", "constant", "physics", "gp_toolweb", "sim_thresholds")
VALUES = {"physics": "physics_value", "gp_toolweb": "gp_toolweb_value", "ours": "value"}


def grouped_folds(tools, k: int, seed: int) -> dict[str, int]:
    """Fold (0 .. k-1) of each tool, whole categories per fold: categories in a seeded order,
    each to the fold with the fewest tools so far."""
    tools = sorted(set(tools))
    cats = pd.Series(tools).groupby([category(t) for t in tools]).apply(list)
    order = np.random.default_rng(seed).permutation(len(cats))
    sizes, fold_of = np.zeros(k, int), {}
    for i in order:
        fold = int(np.argmin(sizes))
        for tool in cats.iloc[i]:
            fold_of[tool] = fold
        sizes[fold] += len(cats.iloc[i])
    return fold_of


def learning_runs(folder: Path, augmented: pd.DataFrame) -> list[pd.DataFrame]:
    """The augmented p-tools one task's learning stage simulated (``data/learning/<task>``):
    its first set (chunks labelled by ``augmented`` row) and its balanced set."""
    runs = []
    chunks = sorted((Path(folder) / "first").glob("chunk_*.parquet"))
    if chunks:
        first = pd.concat([pd.read_parquet(c) for c in chunks], ignore_index=True)
        rows = augmented.loc[first["ptool"].to_numpy(), KINDS + list(VECTOR_NAMES)]
        runs.append(rows.reset_index(drop=True).assign(value=first["value"].to_numpy()))
    balanced = Path(folder) / "balanced.parquet"
    if balanced.is_file():
        runs.append(pd.read_parquet(balanced)[KINDS + list(VECTOR_NAMES) + ["value"]])
    if not runs:
        raise PtoolError(f"{folder}: no simulated training p-tools; run the learning stage first")
    return runs


def training_runs(augmented: pd.DataFrame, runs: list[pd.DataFrame],
                  ptools: pd.DataFrame) -> pd.DataFrame:
    """The learning stage's simulated augmented p-tools, each with its parents' clouds.

    ``runs`` are tables of simulated p-tools (the 21 `VECTOR_NAMES`, the part kinds and
    ``value``); they are matched to ``augmented`` rows by p-tool key, and ``parent_a`` /
    ``parent_b`` (row labels of ``ptools``) give ``cloud_a`` / ``cloud_b``.
    """
    table = pd.concat(runs, ignore_index=True)
    table = table.assign(key=ptool_keys(table)).drop_duplicates("key")
    parents = augmented.assign(key=ptool_keys(augmented)).drop_duplicates("key")
    parents = parents.set_index("key")[["parent_a", "parent_b"]]
    table = table.join(parents, on="key", how="inner")
    clouds = ptools["cloud"]
    return table.assign(cloud_a=clouds.loc[table.parent_a].to_numpy(),
                        cloud_b=clouds.loc[table.parent_b].to_numpy())


@dataclass(frozen=True)
class FoldData:
    """What one task's folds learn from and are checked against.

    ptools : ToolWeb p-tools with ``cloud`` and ``value`` (their simulated value, NaN = failed)
    augmented : simulated augmented p-tools with ``value``, ``cloud_a`` and ``cloud_b``
    labels : one row per labelled tool: ``tool``, ``rating``
    """

    ptools: pd.DataFrame
    augmented: pd.DataFrame
    labels: pd.DataFrame


def task_data(task: str, ptools: pd.DataFrame, augmented: pd.DataFrame, labels: pd.DataFrame,
              sim_dir, learning_dir) -> FoldData:
    """One task's `FoldData`: ``ptools`` with the simulate stage's values
    (``sim_dir``/<task>.parquet), the augmented p-tools the learning stage simulated
    (``learning_dir``/<task>, `learning_runs`) and ``labels``' ratings for the task."""
    sim = pd.read_parquet(Path(sim_dir) / f"{task}.parquet")
    own = ptools.loc[ptools.index.intersection(sim.index)].assign(value=sim["value"])
    runs = training_runs(augmented, learning_runs(Path(learning_dir) / task, augmented), ptools)
    return FoldData(own, runs, labels[labels.task == task][["tool", "rating"]])


def best_values(ptools: pd.DataFrame) -> dict[str, np.ndarray]:
    """Each cloud's p-tool training values (failed = the task's lowest value)."""
    values = training_values(ptools)
    return {tool: values[idx] for tool, idx in ptools.groupby("cloud").indices.items()}


def calibration_points(data: FoldData) -> pd.DataFrame:
    """Each labelled tool's best simulated value beside its label: the points the thresholds
    are calibrated on (``dvc plots show`` draws them)."""
    best = pd.Series({tool: values.max() for tool, values in best_values(data.ptools).items()})
    labels = data.labels.set_index("tool")["rating"]
    common = sorted(set(best.index) & set(labels.index))
    return pd.DataFrame({"tool": common, "best_value": best[common].to_numpy(),
                         "label": labels[common].astype(int).to_numpy()})


def fold_baselines(task: str, by_tool: dict[str, np.ndarray], labels: pd.DataFrame,
                   train: set[str], steps: int) -> tuple:
    """What the training folds give every method: the thresholds calibrated on each training
    tool's best simulated value (``by_tool``, `best_values`) against its label, and the best
    constant rating of their labels (``labels``: ``tool``, ``rating``). Returns (Calibration,
    constant rating)."""
    rated = labels.set_index("tool")["rating"]
    known = [t for t in sorted(train) if t in by_tool]
    cal = calibrate_thresholds({t: by_tool[t] for t in known}, {t: int(rated[t]) for t in known},
                               steps=steps)
    return cal, constant_ratings(labels[labels.tool.isin(train)].assign(task=task))[task]


def fold_training_rows(data: FoldData, train: set[str], size: int, seed: int) -> pd.DataFrame:
    """What a fold's task function learns from: the p-tools of the clouds in ``train``
    (`gp_tools`) and the augmented p-tools both of whose parents are in it, at most ``size``
    of them (`training_rows`, the learning stage's recipe)."""
    own = data.ptools[data.ptools.cloud.isin(train)]
    aug = data.augmented[data.augmented.cloud_a.isin(train) & data.augmented.cloud_b.isin(train)]
    return training_rows(own, aug, size, seed)


def fit_fold_gp(data: FoldData, train: set[str], fit_size: int, seed: int,
                gp_params: dict, extra: pd.DataFrame | None = None) -> tuple[TaskFunction, int]:
    """The task function of one fold and the number of p-tools it learnt from: its
    `fold_training_rows` (at most ``fit_size``), then the ``extra`` rows (a trial's; the same
    columns) after them."""
    rows = fold_training_rows(data, train, fit_size, seed)
    if extra is not None:
        rows = pd.concat([rows, extra[rows.columns]], ignore_index=True)
    X = rows[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    return TaskFunction(random_state=seed, **gp_params).fit(X, training_values(rows)), len(rows)


def gp_tools(data: FoldData, held_out: list[str]) -> set[str]:
    """The clouds a fold's task function learns from: every cloud outside the held-out tools'
    categories, those without the task's label included (the shipped model learns from them)."""
    categories = {category(t) for t in held_out}
    return {c for c in data.ptools.cloud.unique() if category(c) not in categories}


@dataclass(frozen=True)
class ScanSet:
    """Every tool's candidates as one kind of scan (clean cloud, simulated Kinect scan) gives
    them; make one per task, since ``checked`` holds that task's runs.

    table : every tool's candidate p-tools (`ptool.evaluation.scans`; ``cloud`` names the tool)
    scw : tool -> its ScW descriptors from the same scan
    checked : this task's checks of ``table``'s rows so far (`chosen_values`), kept from fold
        to fold (each run is deterministic)
    repeated : this task's runs of the chosen candidates over ``check_trials`` runs so far
    """

    table: pd.DataFrame
    scw: dict
    checked: dict = field(default_factory=dict)
    repeated: dict = field(default_factory=dict)


NO_CHOICE = pd.DataFrame(columns=["candidate", "value", "predicted", "std", "check"])


def rate_fold(task: str, data: FoldData, fold_of: dict[str, int], fold: int,
              scans: dict[str, ScanSet], scw_train: dict, settings: dict,
              calibrate_on: str = "web") -> dict[str, pd.DataFrame]:
    """Every method's rating of the held-out tools of one fold, from each kind of scan in
    ``scans`` (name -> `ScanSet`): one table per name, one row per tool.

    The fold's task function, thresholds, constant and ScW are learnt once. The chain's
    thresholds are calibrated on the training tools' chosen values from the ``calibrate_on``
    kind (the clean clouds, as the learning stage calibrates the shipped model's); every other
    kind is checked on the held-out tools alone and rated through them, as a scan is in use.
    ``scw_train`` holds every tool's ScW descriptors from its given
    segments (or its automatic ones where it has none); ``settings`` holds threshold_steps,
    fit_size, seed, gp (TaskFunction parameters), scw_ideal_tools, scw_nu, check_candidates
    (best-ranked candidates simulated per tool, `ptool.assessment.choice.chosen_values`),
    check_trials (runs the chosen one is valued by) and workers (processes they run in).
    """
    if calibrate_on not in scans:
        raise PtoolError(f"calibrate_on = {calibrate_on!r} is not one of the scans {list(scans)}")
    labels = data.labels.set_index("tool")["rating"]
    train = {t for t in labels.index if fold_of.get(t, -1) != fold}
    test = sorted(t for t in labels.index if fold_of.get(t) == fold)
    train_labels = data.labels[data.labels.tool.isin(train)]
    by_tool = best_values(data.ptools)
    cal, constant = fold_baselines(task, by_tool, data.labels, train, settings["threshold_steps"])
    gp, n_train = fit_fold_gp(data, gp_tools(data, test), settings["fit_size"], settings["seed"],
                              settings["gp"])
    try:
        scw = train_scw({t: scw_train[t] for t in train if t in scw_train}, train_labels,
                        settings["scw_ideal_tools"], settings["scw_nu"])
    except PtoolError:  # no training tool rated 4: ScW has nothing to learn from in this fold
        scw = None
    chosen = {}
    for name, scan in scans.items():
        tools = set(test) | (train if name == calibrate_on else set())
        table = scan.table[scan.table.cloud.isin(tools)]
        chosen[name] = chosen_values(table, gp, task, settings["check_candidates"],
                                     score_range(task), settings["seed"], settings["workers"],
                                     scan.checked, settings["check_trials"],
                                     scan.repeated) if len(table) else NO_CHOICE
    chain = chain_calibration(chosen[calibrate_on].value, train_labels,
                              settings["threshold_steps"])[0]
    held = pd.DataFrame({"task": task, "fold": fold, "tool": test,
                         "category": [category(t) for t in test],
                         "truth": labels[test].astype(int).to_numpy(), "constant": constant,
                         "train_ptools": n_train})
    held = physics_ratings(held, data, by_tool, gp, cal.thresholds)
    return {name: scan_ratings(held, chosen[name], chain.thresholds, cal.thresholds, scw,
                               scans[name].scw) for name in scans}


def physics_ratings(held: pd.DataFrame, data: FoldData, by_tool: dict, gp: TaskFunction,
                    thresholds) -> pd.DataFrame:
    """``held`` (one row per held-out ``tool``) with ``physics_value`` and ``gp_toolweb_value``
    (the best simulated and predicted value over the tool's own ToolWeb p-tools) and their
    ratings by the simulation-calibrated ``thresholds``; NaN for a tool without p-tools."""
    held = held.copy()
    own = data.ptools[data.ptools.cloud.isin(held.tool)]
    if len(own):
        predicted = pd.Series(gp.predict(own[list(VECTOR_NAMES)].to_numpy()), index=own.index)
        best = predicted.groupby(own.cloud).max()
        with_own = held.tool.isin(best.index)
        held.loc[with_own, "physics_value"] = [float(by_tool[t].max()) for t in held.tool[with_own]]
        held.loc[with_own, "gp_toolweb_value"] = best[held.tool[with_own]].to_numpy()
    for method in ("physics", "gp_toolweb"):
        column = VALUES[method]
        if column in held:
            known = held[column].notna()
            held.loc[known, method] = ratings_from_thresholds(held.loc[known, column], thresholds)
    return held


def scan_ratings(held: pd.DataFrame, chosen: pd.DataFrame, chain_thresholds, sim_thresholds,
                 scw, scw_test: dict) -> pd.DataFrame:
    """``held`` with each tool's chosen candidate from one kind of scan (``chosen``, index:
    tool; ``value``, ``predicted``, ``std``, ``check``), its rating by the ``chain_thresholds``
    and the ``sim_thresholds``, and its ScW rating (``scw``: (model, thresholds) or None)
    from ``scw_test``; NaN where the tool could not be assessed."""
    frame = held.copy()
    rated = frame.tool.isin(chosen.index).to_numpy()
    picked = chosen.loc[frame.tool[rated]]
    for column in ("value", "predicted", "std", "check"):
        frame.loc[rated, column] = picked[column].to_numpy()
    frame.loc[rated, "ours"] = ratings_from_thresholds(picked["value"], chain_thresholds)
    frame.loc[rated, "sim_thresholds"] = ratings_from_thresholds(picked["value"], sim_thresholds)
    known = frame.tool.isin(list(scw_test)).to_numpy()
    if scw is not None and known.any():
        scores = [scw[0].score(scw_test[t]) for t in frame.tool[known]]
        frame.loc[known, "scw"] = ratings_from_thresholds(scores, scw[1])
    return frame


def fold_metrics(rows: pd.DataFrame, draws: int, seed: int) -> pd.DataFrame:
    """Metric 1 of every method (and random ratings) and the Spearman correlation of every
    value with the labels, per (task, fold) and pooled over tasks per fold; unrated tools
    count as rated 1 (as a test tool that cannot be assessed)."""
    records = []
    groups = [(task, fold, g) for (task, fold), g in rows.groupby(["task", "fold"])]
    groups += [("pooled", fold, g) for fold, g in rows.groupby("fold")]
    for task, fold, g in groups:
        truth = g["truth"].to_numpy()
        record = {"task": task, "fold": fold, "tools": len(g),
                  "random": random_baseline(truth, draws=draws, seed=seed).mean}
        for method in METHODS:
            if method in g:
                record[method] = metric1(g[method].fillna(1).astype(int), truth)
        for method, column in VALUES.items():
            known = g[column].notna() if column in g else None
            if known is not None and known.sum() > 2 and g.loc[known, column].nunique() > 1 \
                    and np.ptp(truth[known]) > 0:
                record[f"spearman_{method}"] = float(spearmanr(g.loc[known, column],
                                                               truth[known]).statistic)
        records.append(record)
    return pd.DataFrame(records)


def summary(metrics: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread (std) over folds of every figure, per task and pooled."""
    figures = [c for c in metrics if c not in ("task", "fold", "tools")]
    grouped = metrics.groupby("task", sort=False)[figures]
    return grouped.mean().join(grouped.std(ddof=0).add_suffix("_std")).join(
        metrics.groupby("task", sort=False)["tools"].sum())
