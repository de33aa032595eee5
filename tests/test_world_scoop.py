"""Scooping grains: the wrist holds at most WRIST_TORQUE_NM about the grasp."""
import numpy as np

from ptool.sim import scooping
from ptool.sim.run import simulate
from sim_tools import ptool


def frying_pan(mass_kg):
    """A 20 cm wide, 4 cm deep flat-bottomed pan at the end of a 16 cm handle."""
    return ptool(grasp=(0.01, 0.01, 0.08), action=(0.1, 0.1, 0.04), vec=(0, 0, 0.18),
                 mass=mass_kg, ashape=(0.2, 1))


def test_light_pan_keeps_its_grains_heavy_pan_droops_and_pours_them():
    """0.3 kg about the grasp weighs about 0.6 N m (held); 1 kg about 1.8 N m (the wrist gives)."""
    light = simulate(frying_pan(0.3), "scooping_grains", seed=0, trials=1,
                     action_kind="superparaboloid")
    heavy = simulate(frying_pan(1.0), "scooping_grains", seed=0, trials=1,
                     action_kind="superparaboloid")
    assert light.ok and heavy.ok
    assert light.value >= 0.8 * scooping.SCORE_RANGE[1], light
    assert heavy.value <= 0.1 * scooping.SCORE_RANGE[1], heavy


def test_score_within_range_and_deterministic():
    a, b = (simulate(frying_pan(0.3), "scooping_grains", seed=1, trials=1,
                     action_kind="superparaboloid") for _ in range(2))
    assert a.values == b.values
    lo, hi = scooping.SCORE_RANGE
    assert lo <= a.value <= hi and np.isfinite(a.value)
