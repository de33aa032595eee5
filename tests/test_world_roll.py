"""Rolling dough: the rolled-flat score, the free roll, the bounded press and push."""
import numpy as np
import pytest

from ptool.sim import rolling
from ptool.sim.run import simulate
from sim_tools import FORK, ptool

# a cylinder with its handle on its axis (a rolling pin) vs a thin light stick on the same axis
ROLLER = ptool(grasp=(0.012, 0.012, 0.05), action=(0.025, 0.025, 0.12), vec=(0, 0, 0.17),
               euler=(0, 0, 0), mass=0.8, ashape=(0.2, 1))
THIN = ptool(grasp=(0.004, 0.004, 0.05), action=(0.004, 0.004, 0.07), vec=(0, 0, 0.12),
             euler=(0, 0, 0), mass=0.01, ashape=(0.2, 1))


def test_score_is_ten_times_the_share_rolled_flat():
    start = np.full(100, 0.010)
    h = start.copy()
    none = np.zeros(100)
    assert rolling.dough_score(h, none, start - h) == 0.0
    h[:50] = rolling.H_FLAT
    dropped = start - h
    assert rolling.dough_score(h, none, dropped) == 0.0                   # flattened by sliding
    assert rolling.dough_score(h, dropped, dropped) == pytest.approx(5.0)  # all of it rolled
    assert rolling.dough_score(h, dropped / 2, dropped) == pytest.approx(2.5)
    floor = np.full(100, rolling.H_FLOOR)
    assert rolling.dough_score(floor, start - floor, start - floor) == rolling.SCORE_RANGE[1]


def test_rolling_pin_flattens_more_than_a_thin_stick():
    pin = simulate(ROLLER, "rolling_dough", seed=0, trials=2)
    stick = simulate(THIN, "rolling_dough", seed=0, trials=2)
    assert pin.ok and pin.value > 8.0
    assert pin.value > (stick.value if stick.ok else 0.0) + 4.0


def test_the_same_roller_dragged_without_turning_scores_little(monkeypatch):
    rolled = simulate(ROLLER, "rolling_dough", seed=0, trials=2)
    monkeypatch.setattr(rolling, "ROLL_FRICTION_NM", 1e3)  # the hand holds the roll still
    dragged = simulate(ROLLER, "rolling_dough", seed=0, trials=2)
    assert rolled.ok and dragged.ok
    assert rolled.value > 8.0 and dragged.value < 2.0


def test_a_body_that_cannot_roll_stalls_under_the_bounded_push(monkeypatch):
    """A thin plate on a handle (a fork) cannot turn about the roll axis: pushed with at most
    ADVANCE_N it stalls, where a 200 N push tumbled it across the dough."""
    pushed = simulate(FORK, "rolling_dough", seed=0, trials=2)
    assert set(pushed.reasons) == {"stuck"}
    monkeypatch.setattr(rolling, "ADVANCE_N", 200.0)
    shoved = simulate(FORK, "rolling_dough", seed=0, trials=2)
    assert shoved.ok and shoved.value > 2.0
