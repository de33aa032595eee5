"""Assessing a tool: the chosen parts map back onto the input points, the pose is consistent,
and bad input gives one clear error."""
import dataclasses
import json

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from ptool import PtoolError
from ptool.assessment.assess import assess
from ptool.assessment.choice import UNCHECKED
from ptool.assessment.candidates import candidates, clean_points
from ptool.learning.gp import TaskFunction
from ptool.learning.model_files import TaskModel, load_task_model
from ptool.learning.stage import score_range
from ptool.geometry.ptool import VECTOR_LOWER, VECTOR_NAMES, VECTOR_UPPER
from ptool.learning.calibration import ratings_from_thresholds
from ptool.sim.run import simulate

TASK = "hammering_nail"


def hammer(seed=0):
    """A handle (cylinder along z, 24 cm) and a wide head (10 x 3 x 3 cm box) on top."""
    rng = np.random.default_rng(seed)
    t, z = rng.uniform(0, 2 * np.pi, 3000), rng.uniform(-0.12, 0.12, 3000)
    handle = np.column_stack([0.012 * np.cos(t), 0.012 * np.sin(t), z])
    head = rng.uniform([-0.05, -0.015, 0.12], [0.05, 0.015, 0.15], (1500, 3))
    return np.vstack([handle, head]), np.repeat([0, 1], [3000, 1500])


@pytest.fixture(scope="module")
def model():
    """A task function that prefers a long thin grasp part (a3 large, a1 small): a handle."""
    rng = np.random.default_rng(0)
    X = rng.uniform(VECTOR_LOWER, VECTOR_UPPER, (300, 21))
    X[:, :3] = rng.uniform(0.005, 0.2, (300, 3))
    y = X[:, 2] - 3 * X[:, 0]
    relevant = np.full(21, 1e3)
    relevant[[0, 2]] = 3.0
    gp = TaskFunction(optimize=False, length_scale=relevant, noise_variance=1e-4).fit(X, y)
    return TaskModel(TASK, gp, (0.0, 0.02, 0.05), X[np.argmax(y)], ("superquadric",) * 2,
                     score_range(TASK), 0)


def test_segmented_hammer_is_held_by_its_handle(model):
    points, segments = hammer()
    a = assess(points, 0.5, TASK, segments=segments, models={TASK: model})
    handle = np.isin(a.grasp_indices, np.arange(3000))
    assert handle.sum() > 0.9 * 3000 and handle.mean() > 0.75   # (a seed cut may take a
    assert np.isin(a.action_indices, np.arange(3000, 4500)).all()  # slice of the head too)
    assert not set(a.grasp_indices) & set(a.action_indices)
    assert abs(a.grasp_axis[2]) > 0.95                      # along the handle
    assert_allclose(a.grasp_center, [0, 0, 0], atol=0.02)
    assert a.action_center[2] > 0.1                         # the head, up top
    assert 1 <= a.rating <= 4 and a.std >= 0
    assert_allclose(np.linalg.norm(a.quaternion), 1.0)
    json.dumps(a.to_dict())


def test_the_best_simulated_of_the_top_candidates_rates_the_tool(model):
    points, segments = hammer()
    unchecked = assess(points, 0.5, TASK, segments=segments, models={TASK: model})
    assert unchecked.check == UNCHECKED and unchecked.value == unchecked.predicted
    cands = candidates(points, 0.5, segments)
    X = cands.table[list(VECTOR_NAMES)].to_numpy()
    order = np.argsort(-model.gp.predict(X), kind="stable")
    kinds = cands.table[["grasp_kind", "action_kind"]].to_numpy()
    runs = [simulate(X[i], TASK, seed=0, trials=1, grasp_kind=kinds[i, 0],
                     action_kind=kinds[i, 1]).value for i in order[:3]]
    models = {TASK: dataclasses.replace(model, check_candidates=3)}
    checked = assess(points, 0.5, TASK, segments=segments, models=models)
    assert checked.check == "" and checked.value == np.nanmax(runs)
    in_pool = assess(points, 0.5, TASK, segments=segments, models=models, workers=2)
    assert in_pool.to_dict() == checked.to_dict()          # the pool changes no run
    assert_allclose(checked.ptool.to_vector(), X[order[int(np.nanargmax(runs))]])
    assert checked.rating == ratings_from_thresholds([checked.value], model.thresholds)[0]
    assert checked.predicted <= unchecked.predicted


def test_a_failed_check_scores_the_floor_and_keeps_the_first_choice(monkeypatch):
    from ptool.assessment import choice as check_module
    from ptool.sim.run import SimResult

    failed = SimResult(TASK, float("nan"), False, "no contact", (float("nan"),),
                       ("no contact",), 1)
    monkeypatch.setattr(check_module, "simulate", lambda *args, **kwargs: failed)
    table = pd.DataFrame(np.tile(np.asarray(VECTOR_LOWER) + 0.5 * (np.asarray(VECTOR_UPPER)
                                                                   - VECTOR_LOWER), (3, 1)),
                         columns=list(VECTOR_NAMES)).assign(grasp_kind="superquadric",
                                                            action_kind="superquadric")
    first, result = check_module.checked_choice(table, [0.7, 0.5, 0.2], TASK, 2, 0.0)
    assert first == 0 and result == (0.0, "simulation failed (no contact)")  # the score's floor
    with pytest.raises(PtoolError, match="whole number"):
        check_module.checked_choice(table, [0.7, 0.5, 0.2], TASK, -1, 0.0)


def test_the_chosen_candidate_is_valued_by_the_mean_of_its_runs(monkeypatch):
    from ptool.assessment import choice as check_module
    from ptool.sim.run import SimResult

    def fake(vector, task, seed=0, trials=1, **kinds):    # trial 0: the first input; then
        runs = (vector[0], float("nan"), vector[0] / 2)[:trials]   # a failure, half of it
        return SimResult(task, float(np.nanmean(runs)), True, "", runs,
                         ("", "no contact", "")[:trials], int(trials > 1))
    monkeypatch.setattr(check_module, "simulate", fake)
    table = pd.DataFrame(np.tile(np.asarray(VECTOR_LOWER) + 0.5 * (np.asarray(VECTOR_UPPER)
                                                                   - VECTOR_LOWER), (3, 1)),
                         columns=list(VECTOR_NAMES), index=[4, 8, 6]).assign(
        grasp_kind="superquadric", action_kind="superquadric", cloud="a")
    table[VECTOR_NAMES[0]] = [0.2, 0.6, 0.9]               # the third is not among the 2 checked
    first, once = check_module.checked_choice(table, [0.7, 0.5, 0.2], TASK, 2, -1.0)
    assert first == 1 and once == (0.6, "")
    first, thrice = check_module.checked_choice(table, [0.7, 0.5, 0.2], TASK, 2, -1.0,
                                                trials=3)
    assert first == 1 and thrice.value == pytest.approx((0.6 - 1.0 + 0.3) / 3)  # failed: floor
    assert thrice.reason == "simulation failed (1 of 3 runs: no contact)"
    with pytest.raises(PtoolError, match="whole number >= 1"):
        check_module.checked_choice(table, [0.7, 0.5, 0.2], TASK, 2, -1.0, trials=0)

    class Ranked:                                            # the table's order, best first
        def predict(self, X, return_std=False):
            mean = -np.arange(len(X), dtype=float)
            return (mean, np.ones(len(X))) if return_std else mean
    repeated = {}
    chosen = check_module.chosen_values(table, Ranked(), TASK, 2, (-1.0, 1.0), trials=3,
                                        repeated=repeated)
    assert chosen.loc["a", "candidate"] == 8 and chosen.loc["a", "value"] == thrice.value
    assert set(repeated) == {8}                              # kept for the next fold


def test_checks_do_not_depend_on_the_number_of_processes():
    from ptool.assessment.choice import check_many, check_pool

    rng = np.random.default_rng(3)
    table = pd.DataFrame(rng.uniform(VECTOR_LOWER, VECTOR_UPPER, (3, 21)),
                         columns=list(VECTOR_NAMES), index=[7, 3, 5])
    table[["grasp_kind", "action_kind"]] = "superquadric"
    with check_pool(1) as none, check_pool(2) as pool:
        assert none is None
        one, two = (check_many(table, TASK, 0.0, pool=p) for p in (none, pool))
    pd.testing.assert_frame_equal(one, two)
    assert list(one.index) == [7, 3, 5]


def test_unsegmented_cloud_in_millimetres_is_converted_and_seeded(model):
    points, _ = hammer()
    a = assess(points * 1000, 0.5, TASK, models={TASK: model})
    assert any("millimetres" in note for note in a.notes)
    assert np.ptp(points[a.grasp_indices][:, 2]) > 0.1
    assert len(a.grasp_indices) + len(a.action_indices) <= len(points)


def test_same_seed_same_answer(model):
    points, segments = hammer()
    first = assess(points, 0.5, TASK, segments=segments, models={TASK: model}).to_dict()
    again = assess(points, 0.5, TASK, segments=segments, models={TASK: model}).to_dict()
    assert first == again


def test_two_processes_give_the_same_candidates():
    points, _ = hammer()
    one, two = (candidates(points, 0.5, workers=w) for w in (1, 2))
    pd.testing.assert_frame_equal(one.table, two.table)
    assert [p.to_vector().tolist() for p in one.ptools] == [p.to_vector().tolist() for p in two.ptools]
    for a, b in zip(one.labelings, two.labelings, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("points, message", [
    (np.zeros((0, 3)), "no points"),
    (np.zeros((1, 3)), "at least 10"),
    (np.ones((50, 3)), "all points coincide"),
    (np.full((50, 3), np.nan), "NaN or infinite"),
    (np.random.default_rng(0).random((50, 3)) * 1e7, "too large even in millimetres"),
    (np.zeros((50, 2)), r"shape \(n, 3\)"),
])
def test_bad_points(points, message):
    with pytest.raises(PtoolError, match=message):
        clean_points(points)


@pytest.mark.parametrize("mass", [-1.0, 0.0, 500.0, float("nan")])
def test_bad_mass(model, mass):
    points, segments = hammer()
    with pytest.raises(PtoolError, match="mass"):
        assess(points, mass, TASK, segments=segments, models={TASK: model})


def test_unknown_task_and_missing_models(tmp_path):
    points, _ = hammer()
    with pytest.raises(PtoolError, match="unknown task 'juggling'"):
        assess(points, 0.5, "juggling", models=tmp_path)
    with pytest.raises(PtoolError, match="no model for task"):
        assess(points, 0.5, TASK, models=tmp_path)


def test_model_files_round_trip_and_corruption_is_refused(model, tmp_path):
    model.save(tmp_path)
    loaded = load_task_model(TASK, tmp_path)
    X = np.tile(model.ideal_vector, (3, 1))
    assert_allclose(loaded.predict(X)[0], model.predict(X)[0])
    assert loaded.thresholds == model.thresholds
    assert loaded.score_range == model.score_range
    assert loaded.check_candidates == model.check_candidates
    assert loaded.check_trials == model.check_trials == 1
    meta = json.loads((tmp_path / f"{TASK}.json").read_text())
    (tmp_path / f"{TASK}.json").write_text(json.dumps({k: v for k, v in meta.items()
                                                       if k != "check_trials"}))
    assert load_task_model(TASK, tmp_path).check_trials == 1   # before the field: trial 0 alone
    (tmp_path / f"{TASK}.json").write_text(json.dumps(meta | {"check_trials": 0}))
    with pytest.raises(PtoolError, match="corrupted model file"):
        load_task_model(TASK, tmp_path)
    for key in ("score_range", "check_candidates"):           # a model file from before the field
        (tmp_path / f"{TASK}.json").write_text(json.dumps({k: v for k, v in meta.items()
                                                           if k != key}))
        with pytest.raises(PtoolError, match=f"no {key.replace('_', ' ')}"):
            load_task_model(TASK, tmp_path)
    (tmp_path / f"{TASK}.json").write_text(json.dumps(meta | {"check_candidates": -1}))
    with pytest.raises(PtoolError, match="corrupted model file"):
        load_task_model(TASK, tmp_path)
    (tmp_path / f"{TASK}.json").write_text("[1, 2]")
    with pytest.raises(PtoolError, match="corrupted model file"):
        load_task_model(TASK, tmp_path)
    (tmp_path / f"{TASK}.json").write_text("{not json")
    with pytest.raises(PtoolError, match="corrupted model file"):
        load_task_model(TASK, tmp_path)
    model.save(tmp_path)
    (tmp_path / f"{TASK}.npz").write_bytes(b"\x80\x04pickle")
    with pytest.raises(PtoolError, match="not a valid task-function file"):
        load_task_model(TASK, tmp_path)


def test_centimetres_are_told_from_millimetres():
    points, _ = hammer()
    in_cm, notes = clean_points(points * 100)
    assert_allclose(in_cm, points) and "centimetres" in notes[0]
    in_mm, notes = clean_points(points * 1000)
    assert_allclose(in_mm, points) and "millimetres" in notes[0]


def test_given_segments_come_back_point_for_point():
    points, segments = hammer()
    many, labels = np.vstack([points] * 5), np.tile(segments, 5)   # 22 500 points: downsampled
    cands = candidates(many, 0.5, segments=labels)
    assert any("downsampled" in note for note in cands.notes)
    np.testing.assert_array_equal(cands.labelings[0], labels)
