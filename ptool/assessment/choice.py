"""Which candidate p-tool a tool is rated by and held as, and its value.

Our addition to the paper: the task function's best candidates are checked in the task's world.

The task function ranks a tool's candidate p-tools well enough to choose where to hold it and
how to orient it, but what it predicts for a tool unlike its training categories is poor: held
out on the validate stage's folds, scooping's bowls are predicted under 10 grains where they
scoop 54. So the ``k`` candidates it ranks highest are simulated, as the training p-tools were
(`ptool.sim.run.simulate`, trial 0: the nominal placement), and the tool is held as the one
that does best. It is rated by that candidate's mean over its first ``trials`` runs (trial 0,
then runs with placement jitter, as the simulate stage runs the training p-tools; 1: trial 0
alone). A run that fails (it never touched the target, got stuck or timed out) did not do the
task: it scores the score's floor, as a failed training p-tool does, with the failure's
reason. ``k = 0`` simulates nothing: the task function's first choice and value (the paper's
rule).
"""
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import nullcontext
from typing import NamedTuple

import numpy as np
import pandas as pd

from ptool.errors import PtoolError
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.learning.gp import TaskFunction
from ptool.sim.run import simulate

UNCHECKED = "not simulated (0 candidates checked)"


class Check(NamedTuple):
    """A candidate's value (task units) and why it is not simulated ("" when it is)."""

    value: float
    reason: str


def check(vector: np.ndarray, kinds: tuple[str, str], task: str, floor: float,
          seed: int = 0, trials: int = 1) -> Check:
    """The simulated value of p-tool ``vector`` (21,) with part ``kinds`` in ``task``: the mean
    of its first ``trials`` runs (trial t seeded from (seed, t); trial 0 is the nominal
    placement), a failed run at ``floor`` (the task score's), with the first failure's reason."""
    result = simulate(np.asarray(vector, dtype=np.float64), task, seed=seed, trials=trials,
                      grasp_kind=kinds[0], action_kind=kinds[1])
    value = float(np.mean(np.where(np.isfinite(result.values), result.values, floor)))
    failed = [reason for reason in result.reasons if reason]
    if not failed:
        return Check(value, "")
    runs = f"{len(failed)} of {trials} runs: " if trials > 1 else ""
    return Check(value, f"simulation failed ({runs}{failed[0]})")


def _check_row(item: tuple) -> Check:
    return check(*item)


def check_pool(workers: int):
    """A context giving the process pool `check_many` runs in: ``workers`` processes, or None
    (this process) when ``workers`` <= 1."""
    return ProcessPoolExecutor(workers) if workers > 1 else nullcontext()


def check_many(table: pd.DataFrame, task: str, floor: float, seed: int = 0,
               pool: Executor | None = None, trials: int = 1) -> pd.DataFrame:
    """`check` of every row of ``table`` (the 21 `VECTOR_NAMES` and the part kinds) over
    ``trials`` runs, in ``pool`` (`check_pool`; None: this process). Returns ``value`` and
    ``reason`` with ``table``'s index."""
    vectors = table[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    kinds = zip(table["grasp_kind"].astype(str), table["action_kind"].astype(str))
    items = [(v, k, task, floor, seed, trials) for v, k in zip(vectors, kinds)]
    if pool is not None and len(items) > 1:
        checks = list(pool.map(_check_row, items, chunksize=min(8, 1 + len(items) // 16)))
    else:
        checks = [_check_row(item) for item in items]
    return pd.DataFrame(checks, columns=["value", "reason"], index=table.index)


def pick(checks: pd.DataFrame) -> int:
    """Position, among one tool's checked candidates (``value``; the task function's order,
    best first), of the one it is rated by: the highest value, the first on ties."""
    return int(np.argmax(checks["value"].to_numpy()))


def checked_count(k, least: int = 0, what: str = "candidates to check") -> int:
    """``k`` as a whole number of ``what``, at least ``least``, or `PtoolError`."""
    if not isinstance(k, (int, np.integer)) or isinstance(k, bool) or k < least:
        raise PtoolError(f"the number of {what} must be a whole number >= {least}; got {k!r}")
    return int(k)


def trial_count(trials) -> int:
    """``trials`` as the number of runs a chosen candidate is valued by (at least 1), or
    `PtoolError`."""
    return checked_count(trials, 1, "runs a chosen candidate is valued by")


def checked_choice(table: pd.DataFrame, predicted, task: str, k: int, floor: float,
                   seed: int = 0, pool: Executor | None = None,
                   trials: int = 1) -> tuple[int, Check]:
    """Position in ``table`` (one tool's candidates in the task function's order, best first,
    with their ``predicted`` values) of the candidate the tool is rated by, and its value:
    `check_many` of the first ``k`` (trial 0; a failed run: ``floor``; in ``pool``), `pick`,
    and the one picked checked over ``trials`` runs; the first with its predicted value and
    `UNCHECKED` when ``k = 0``."""
    trials = trial_count(trials)
    if checked_count(k) == 0:
        return 0, Check(float(np.asarray(predicted)[0]), UNCHECKED)
    checks = check_many(table.iloc[:k], task, floor, seed, pool)
    best = pick(checks)
    if trials > 1:
        checks = check_many(table.iloc[[best]], task, floor, seed, pool, trials)
        return best, Check(float(checks["value"].iloc[0]), str(checks["reason"].iloc[0]))
    return best, Check(float(checks["value"].iloc[best]), str(checks["reason"].iloc[best]))


def cached_checks(table: pd.DataFrame, task: str, floor: float, seed: int, workers: int,
                  checked: dict, trials: int = 1) -> pd.DataFrame:
    """`check_many` over ``trials`` runs of the rows of ``table`` that ``checked`` (index ->
    `Check`, this task's, seed's and number of runs' so far) does not hold yet, added to it;
    returns every row's ``value`` and ``reason``. The runs are deterministic, so a cached one
    is the run it stands for."""
    new = [i for i in table.index if i not in checked]
    if new:
        with check_pool(workers) as pool:
            runs = check_many(table.loc[new], task, floor, seed, pool, trials)
        checked.update((i, Check(v, r)) for i, v, r in zip(runs.index, runs.value, runs.reason))
    return pd.DataFrame([checked[i] for i in table.index], columns=["value", "reason"],
                        index=table.index)


def kind_diverse(ranked: pd.DataFrame, k: int) -> pd.DataFrame:
    """The candidates to check: each cloud's first ``k`` rows of ``ranked`` (sorted by
    ``cloud`` and ``order``, the rank key, lowest first; with ``action_kind``), where those
    rows share one action kind, the last replaced by the cloud's best-ranked row of another
    kind, when it has one and ``k`` >= 2. Returns rows of ``ranked``, sorted as it is."""
    top = ranked.groupby("cloud").head(k)
    if k < 2:
        return top
    if ranked.action_kind.isna().any():
        raise PtoolError("a candidate has no action kind; every candidate needs one")
    kind = top.groupby("cloud").action_kind
    uniform = kind.nunique() == 1
    other = ranked[ranked.action_kind != ranked.cloud.map(kind.first())]
    swap_in = other[other.cloud.map(uniform).astype(bool)].groupby("cloud").head(1)
    last = top.groupby("cloud").tail(1)
    swap_out = last[last.cloud.isin(swap_in.cloud)]
    return pd.concat([top.drop(swap_out.index), swap_in]).sort_values(["cloud", "order"],
                                                                      kind="stable")


def chosen_values(scans: pd.DataFrame, gp: TaskFunction, task: str, k: int,
                  value_range: tuple[float, float], seed: int = 0, workers: int = 1,
                  checked: dict | None = None, trials: int = 1,
                  repeated: dict | None = None, diverse: bool = False) -> pd.DataFrame:
    """`checked_choice` for each of many scanned tools, as `ptool.assessment.assess.choose`
    makes it.

    ``scans`` holds candidate p-tools (the 21 `VECTOR_NAMES` and the part kinds) of many tools,
    ``cloud`` naming the tool. Each tool's ``k`` candidates with the highest predicted mean
    are simulated (trial 0; `cached_checks` in ``workers`` processes, reusing and filling
    ``checked`` when given), the one with the highest value kept (a failed run: the floor of
    ``value_range``, the task score's) and valued by its mean over ``trials`` runs (reusing
    and filling ``repeated``, those runs so far, when ``trials`` > 1); with ``k = 0`` the
    first, unsimulated. With ``diverse``, the candidates checked are `kind_diverse`'s.
    Returns one row per tool (index: tool): ``candidate``, its ``scans`` index, ``value``, the
    value rated, ``predicted`` and ``std``, the task function's mean (clipped to
    ``value_range``) and predictive std there (task units), and ``check``, why ``value`` is
    not simulated ("" when it is).
    """
    X = scans[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
    mean = gp.predict(X)
    ranked = scans[["cloud"]].assign(predicted=np.clip(mean, *value_range), order=-mean)
    ranked = ranked.sort_values(["cloud", "order"], kind="stable")
    top = (kind_diverse(ranked.assign(action_kind=scans.action_kind), max(k, 1)) if diverse
           else ranked.groupby("cloud").head(max(k, 1)))
    if checked_count(k):
        checks = cached_checks(scans.loc[top.index], task, value_range[0], seed, workers,
                               {} if checked is None else checked)
    else:
        checks = pd.DataFrame({"value": top.predicted, "reason": UNCHECKED}, index=top.index)
    top = top.join(checks)
    picked = [group.index[pick(group)] for _, group in top.groupby("cloud")]
    rows = top.loc[picked]
    if trial_count(trials) > 1 and k:
        again = cached_checks(scans.loc[picked], task, value_range[0], seed, workers,
                              {} if repeated is None else repeated, trials)
        rows = rows.assign(value=again.value.to_numpy(), reason=again.reason.to_numpy())
    _, std = gp.predict(X[scans.index.get_indexer(picked)], return_std=True)
    return pd.DataFrame({"candidate": picked, "value": rows.value.to_numpy(),
                         "predicted": rows.predicted.to_numpy(), "std": std,
                         "check": rows.reason.to_numpy()}, index=rows.cloud.to_numpy())
