"""Learning one task: calibrate thresholds, train a first task function, balance, retrain,
then calibrate the thresholds the model rates with on the chain's own output.

The steps of the learning stage (paper, Sections IV-B/C), each a small function over tables
with the 21 vector columns `VECTOR_NAMES` plus ``grasp_kind`` and ``action_kind``.
Simulation results come from `ptool.sim.batch.simulate_many` (one row per p-tool, ``value`` the
mean of its valid runs, NaN when every run failed).

A p-tool whose every run failed (the tool never touched the target, got stuck or timed out)
is a tool that cannot do the task: it trains the task function with the task's lowest value,
``FAILED_VALUE`` = 0 (every score formula is bounded below by 0), as in the authors' own
training files (failed p-tools have Y = 0). Keeping them teaches the model where tools fail,
which the lifting task (60 % failures in the authors' runs) needs.
"""
import hashlib
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from ptool.errors import PtoolError
from ptool.io import atomic_write
from ptool.learning.balance import balanced_selection
from ptool.sim.batch import simulate_many
from ptool.sim.run import task_module
from ptool.learning.calibration import Calibration, calibrate_thresholds, ratings_from_thresholds
from ptool.learning.gp import TaskFunction
from ptool.learning.model_files import TaskModel
from ptool.geometry.ptool import VECTOR_NAMES

KINDS = ["grasp_kind", "action_kind"]
FAILED_VALUE = 0.0


def ptool_keys(table: pd.DataFrame) -> pd.Series:
    """A stable key per p-tool (its kinds and its vector to 1e-9), to reuse simulation runs."""
    if table[KINDS].isna().to_numpy().any():
        raise PtoolError("a p-tool has no grasp_kind or action_kind; every part needs its kind")
    rounded = np.round(table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64), 9) + 0.0  # no -0.0
    grasp, action = KINDS
    text = table[grasp].astype(str) + "|" + table[action].astype(str)
    return pd.Series([hashlib.sha1(f"{k}|{v.tobytes().hex()}".encode()).hexdigest()
                      for k, v in zip(text, rounded)], index=table.index)


def save_checks(checked: dict, scans: pd.DataFrame, seed: int, path) -> None:
    """Write one task's candidate checks (``checked``: row of ``scans`` -> (value, reason),
    the `ptool.assessment.choice.Check` that `chosen_values` fills it with, run with ``seed``)
    to the parquet file ``path``, each with its p-tool's key, so that the validate stage
    reuses the runs (`load_checks`)."""
    rows = sorted(checked)
    keys = ptool_keys(scans.loc[rows]).to_numpy() if rows else []
    frame = pd.DataFrame({"row": np.array(rows, dtype=np.int64), "key": keys, "seed": seed,
                          "value": [checked[r][0] for r in rows],
                          "reason": [checked[r][1] for r in rows]})
    with atomic_write(path) as tmp:
        frame.to_parquet(tmp)


def load_checks(path, scans: pd.DataFrame, seed: int) -> dict:
    """The checks `save_checks` wrote that are runs of rows of ``scans`` with ``seed``, as
    row -> (value, reason), the fields of a `ptool.assessment.choice.Check` (a row holding
    another p-tool, or another seed's run, is left out); {} without the file."""
    path = Path(path)
    if not path.is_file():
        return {}
    frame = pd.read_parquet(path)
    frame = frame[(frame.seed == seed) & frame.row.isin(scans.index)]
    if frame.empty:
        return {}
    frame = frame[frame.key.to_numpy() == ptool_keys(scans.loc[frame.row]).to_numpy()]
    return {int(r): (float(v), str(why)) for r, v, why in zip(frame.row, frame.value, frame.reason)}


def training_values(sim: pd.DataFrame) -> np.ndarray:
    """Training targets from simulation rows: the mean value, `FAILED_VALUE` when all failed."""
    return sim["value"].fillna(FAILED_VALUE).to_numpy(dtype=np.float64)


def calibrate(ptools: pd.DataFrame, sim: pd.DataFrame, labels: pd.DataFrame,
              steps: int = 100) -> tuple[Calibration, np.ndarray]:
    """Thresholds from ToolWeb: each labelled tool's best p-tool value against its rating.

    ``ptools`` has a ``cloud`` column (the tool name), ``sim`` the matching ``value`` rows and
    ``labels`` the tool -> rating rows of one task (``tool``, ``rating``). Returns the
    calibration and the ratings (n_tools,) in the order of ``Calibration.best_values``.
    """
    ptools = ptools.loc[ptools.index.intersection(sim.index)]
    values = ptools.assign(value=training_values(sim.loc[ptools.index]))
    by_tool = {tool: group["value"].to_numpy() for tool, group in values.groupby("cloud")}
    rated = labels.set_index("tool")["rating"]
    common = sorted(set(by_tool) & set(rated.index))
    truth = np.array([int(rated[t]) for t in common])
    return calibrate_thresholds({t: by_tool[t] for t in common}, dict(zip(common, truth)),
                                steps=steps), truth


def simulate_reusing(table: pd.DataFrame, task: str, done: list[pd.DataFrame],
                     out_dir, **simulate_kw) -> pd.DataFrame:
    """Simulation rows for ``table``, reusing rows of ``done`` tables (each with a ``key``
    column) for p-tools already simulated; only the rest are run."""
    keys = ptool_keys(table)
    known = pd.concat(done).drop_duplicates("key").set_index("key") if done else pd.DataFrame()
    todo = table[~keys.isin(known.index)]
    fresh = simulate_many(todo, task, out_dir=out_dir, **simulate_kw) if len(todo) else None
    rows = []
    for label, key in keys.items():
        if key in known.index:
            rows.append(known.loc[key].to_dict())
        else:
            rows.append(fresh.loc[label].to_dict())
    result = pd.DataFrame(rows, index=table.index)
    result["key"] = keys
    return result


def task_setting(values: dict, task: str, name: str, hint: str):
    """``task``'s value of the per-task setting ``learning.<name>`` in params.yaml (``values``:
    task -> value), or `PtoolError` saying what to give (``hint``)."""
    if task not in values:
        raise PtoolError(f"learning.{name} has no value for task '{task}'; give one ({hint})")
    return values[task]


def gp_settings(gp: dict, floors: dict, task: str) -> dict:
    """One task's `TaskFunction` parameters: the shared ``gp`` settings with the task's
    length-scale floor (``floors``: task -> lowest length-scale, in standard deviations of each
    input) as the lower length-scale bound, so a task whose values cannot be memorised across
    tools learns a smoother function."""
    floor = task_setting(floors, task, "length_scale_floor",
                         "0.01 is the task function's own lower bound")
    return dict(gp) | {"length_scale_bounds": (float(floor), 1e5)}


def checked_candidates(counts: dict, task: str) -> int:
    """``task``'s number of best-ranked candidates to simulate (``learning.check_candidates``)."""
    return task_setting(counts, task, "check_candidates",
                        "0: rate by the task function's value, the paper's rule")


def checked_trials(counts: dict, task: str) -> int:
    """``task``'s number of runs a chosen candidate is valued by (``learning.check_trials``)."""
    return task_setting(counts, task, "check_trials", "1: trial 0 alone, the nominal placement")


def fit_task_function(table: pd.DataFrame, sim: pd.DataFrame, **gp_params) -> TaskFunction:
    """An exact GP from p-tools to simulated values."""
    X = table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    return TaskFunction(**gp_params).fit(X, training_values(sim.loc[table.index]))


def training_rows(own: pd.DataFrame, augmented: pd.DataFrame, size: int, seed: int) -> pd.DataFrame:
    """What a task function learns from: ToolWeb p-tools (``own``) and simulated augmented
    p-tools, each table with the part kinds, the 21 `VECTOR_NAMES` and ``value`` (NaN: every
    run failed); a seeded subsample of at most ``size`` rows. The learning stage's model and the
    validate stage's fold models are fitted on it, so the chain validated is the one shipped."""
    columns = KINDS + list(VECTOR_NAMES) + ["value"]
    rows = pd.concat([own[columns], augmented[columns]], ignore_index=True)
    if len(rows) > size:
        rows = rows.sample(size, random_state=seed).sort_index()
    return rows


def balanced_set(first: pd.DataFrame, first_sim: pd.DataFrame, pool: pd.DataFrame,
                 model: TaskFunction, thresholds, target: int,
                 seed: int) -> tuple[pd.DataFrame, np.ndarray]:
    """A balanced training set drawn from the first set (rated by their simulated values,
    taken first within each rating: their ratings are known and their runs done) and the pool
    (rated by the first task function); returns the rows and their ratings."""
    first_ratings = ratings_from_thresholds(training_values(first_sim.loc[first.index]), thresholds)
    pool_ratings = ratings_from_thresholds(
        model.predict(pool[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)), thresholds)
    candidates = pd.concat([first[KINDS + list(VECTOR_NAMES)], pool[KINDS + list(VECTOR_NAMES)]],
                           ignore_index=True)
    ratings = np.concatenate([first_ratings, pool_ratings])
    simulated = np.arange(len(ratings)) < len(first)
    chosen = balanced_selection(ratings, target, seed, preferred=simulated)
    return candidates.iloc[chosen].reset_index(drop=True), ratings[chosen]


def score_range(task: str) -> tuple[float, float]:
    """(floor, ceiling) of ``task``'s simulated score, in its units (its world's SCORE_RANGE):
    a task function's value for a tool is clipped to it, as no run can score outside it."""
    low, high = task_module(task).SCORE_RANGE
    return float(low), float(high)


def task_model(task: str, gp: TaskFunction, thresholds, table: pd.DataFrame,
               sim: pd.DataFrame, check_candidates: int, check_trials: int = 1) -> TaskModel:
    """The model to save: the GP, its thresholds, the best simulated training p-tool, the
    task score's range, how many best-ranked candidates an assessment simulates and over how
    many runs the chosen one is valued."""
    best = table.iloc[int(np.argmax(training_values(sim.loc[table.index])))]
    return TaskModel(task, gp, tuple(float(t) for t in thresholds),
                     best[list(VECTOR_NAMES)].to_numpy(dtype=np.float64),
                     (str(best.grasp_kind), str(best.action_kind)), score_range(task),
                     int(check_candidates), int(check_trials))


def toolweb_fit(gp: TaskFunction, ptools: pd.DataFrame, sim: pd.DataFrame, thresholds) -> dict:
    """How the task function predicts the ToolWeb p-tools' own simulated values: RMSE (task
    units), Spearman correlation and the share of p-tools given their simulated rating."""
    held = ptools.loc[ptools.index.intersection(sim.index)]
    truth = training_values(sim.loc[held.index])
    pred = gp.predict(held[list(VECTOR_NAMES)].to_numpy())
    varied = np.ptp(pred) > 0 and np.ptp(truth) > 0       # else no correlation is defined: 0
    return {"rmse": float(np.sqrt(np.mean((pred - truth) ** 2))),
            "spearman": float(np.nan_to_num(spearmanr(pred, truth).statistic)) if varied else 0.0,
            "rating_agreement": float(np.mean(ratings_from_thresholds(pred, thresholds)
                                              == ratings_from_thresholds(truth, thresholds)))}



def chain_calibration(values: pd.Series, labels: pd.DataFrame,
                      steps: int = 100) -> tuple[Calibration, np.ndarray]:
    """Thresholds calibrated on the chain's output: each labelled tool's chosen value
    (`chosen_values`, index: tool) against its rating (``labels``: ``tool``, ``rating``).
    Returns the calibration and the ratings (n_tools,) in the order of its ``best_values``.

    The simulation-calibrated thresholds place the bands on each tool's best value over its
    ToolWeb p-tools, which the chain never outputs: it rates one candidate of 50-100 automatic
    ones, the task function's choice.
    """
    rated = labels.set_index("tool")["rating"]
    common = sorted(set(values.index) & set(rated.index))
    truth = np.array([int(rated[t]) for t in common])
    return calibrate_thresholds({t: [values[t]] for t in common}, dict(zip(common, truth)),
                                steps=steps), truth
