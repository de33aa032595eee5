"""Simulate a p-tool in the five task worlds (PyBullet, DIRECT mode, one fresh client per run).

>>> from ptool.sim.run import simulate
>>> r = simulate(vector_of_21_numbers, "hammering_nail", seed=0)   # doctest: +SKIP
>>> r.value, r.ok, r.n_failed, r.reasons                            # doctest: +SKIP

Each run is seeded from (seed, trial) alone, so results never depend on what ran before or in
which process.  A run that fails physically (no contact, stuck, timeout, unstable physics) gives
NaN and a reason; the p-tool's value is the mean of its valid runs (NaN when none is valid).
Malformed or out-of-range p-tools and unknown tasks raise :class:`ptool.errors.PtoolError`.
See docs/simulation.md for the worlds and how they depart from the authors' Gazebo worlds.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from ptool.errors import PtoolError
from ptool.sim.tool_body import ToolGeometry, tool_geometry
from ptool.sim.world import Unstable, new_client
from ptool.tasks import check_task, get_task

DEFAULT_TRIALS = 3
REASONS = ("no contact", "stuck", "timeout", "unstable physics", "error")


@dataclass(frozen=True)
class RunResult:
    """One simulation run (one trial)."""

    value: float   # NaN when the run failed
    ok: bool
    reason: str    # "" when ok, else one of REASONS (possibly with detail after ": ")


@dataclass(frozen=True)
class SimResult:
    """A p-tool's result over its trials: ``value`` is the mean of the valid runs."""

    task: str
    value: float             # mean of valid runs, NaN when none is valid
    ok: bool                 # at least one valid run
    reason: str              # "" when ok, else the first failed run's reason
    values: tuple            # per-trial values (NaN for failed runs)
    reasons: tuple           # per-trial reasons ("" for valid runs)
    n_failed: int

    @property
    def median(self) -> float:
        """Median of the valid runs (the authors' training files store this)."""
        v = np.asarray(self.values, float)
        v = v[np.isfinite(v)]
        return float(np.median(v)) if v.size else float("nan")


def task_module(task: str):
    """The world module of ``task`` (`ptool.tasks.Task.world`)."""
    return importlib.import_module(get_task(task).world)


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """The random generator of one trial, from (seed, trial) only."""
    return np.random.default_rng(np.random.SeedSequence([int(seed) & 0xFFFFFFFF, int(trial)]))


def as_geometry(ptool_or_vector, grasp_kind="superquadric", action_kind="superquadric"):
    if isinstance(ptool_or_vector, ToolGeometry):
        return ptool_or_vector
    return tool_geometry(ptool_or_vector, grasp_kind=grasp_kind, action_kind=action_kind)


def simulate_run(ptool_or_vector, task: str, seed: int = 0, trial: int = 0,
                 grasp_kind="superquadric", action_kind="superquadric") -> RunResult:
    """One trial of one p-tool in one task world.  Never raises for physics failures."""
    mod = task_module(task)
    geom = as_geometry(ptool_or_vector, grasp_kind, action_kind)
    rng = trial_rng(seed, trial)
    c = new_client(mod.DT_S, mod.SOLVER_ITERATIONS)
    try:
        value, reason, _ = mod.run(c, geom, rng, jitter=1.0 if trial > 0 else 0.0)
    except Unstable:
        value, reason = float("nan"), "unstable physics"
    except PtoolError:
        raise
    except Exception as exc:  # noqa: BLE001 - a crashing simulation is a failed run
        value, reason = float("nan"), f"error: {type(exc).__name__}: {exc}"
    finally:
        c.disconnect()
    value = float(value)
    if not reason and not np.isfinite(value):
        reason = "unstable physics"
    if reason:
        value = float("nan")
    return RunResult(value, not reason, reason)


def simulate(ptool_or_vector, task: str, seed: int = 0, trials: int = DEFAULT_TRIALS,
             grasp_kind="superquadric", action_kind="superquadric") -> SimResult:
    """Simulate a p-tool ``trials`` times in ``task``'s world.

    Parameters
    ----------
    ptool_or_vector : PTool or array-like of 21 numbers (m, rad, kg; REFERENCE layout).
    task : one of `ptool.tasks.TASKS`.
    seed : int; trial ``t`` is seeded from (seed, t).  Trial 0 is the nominal placement; later
        trials add placement jitter and, for rolling, fresh random dough heights.
    trials : int >= 1.
    grasp_kind, action_kind : "superquadric" or "superparaboloid" (vectors only).

    Returns
    -------
    SimResult
    """
    check_task(task)
    if not isinstance(trials, (int, np.integer)) or trials < 1:
        raise PtoolError(f"trials must be a positive integer, got {trials!r}")
    geom = as_geometry(ptool_or_vector, grasp_kind, action_kind)
    runs = [simulate_run(geom, task, seed, t) for t in range(int(trials))]
    vals = np.array([r.value for r in runs], float)
    good = np.isfinite(vals)
    value = float(vals[good].mean()) if good.any() else float("nan")
    reasons = tuple(r.reason for r in runs)
    first_bad = next((r for r in reasons if r), "")
    return SimResult(task, value, bool(good.any()), "" if good.any() else first_bad,
                     tuple(float(v) for v in vals), reasons, int((~good).sum()))
