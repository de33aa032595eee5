"""Ratings of test tools by every method: ours (`assess`), ScW, and the constant rating.

Test tools are assessed as a robot would meet them: from the scan alone (the authors'
segmentation in the PLY is ignored unless ``use_given_segments``), with their labelled mass.
ScW is trained and calibrated on ToolWeb only, from the authors' segments (a cloud that has
none: its automatic segmentation); on a test tool it gets the segmentation our candidates came
from, so each scan is segmented once: the best automatic one, as the original gets CPC
segments (the given segments with ``use_given_segments``).
"""
import hashlib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.assessment.assess import choose
from ptool.assessment.candidates import candidates
from ptool.learning.calibration import calibrate_thresholds, constant_baseline, ratings_from_thresholds
from ptool.errors import PtoolError
from ptool.io import Cloud, load_cloud
from ptool.learning.model_files import load_task_model
from ptool.assessment.scw import ScW, scw_descriptors

POSE_COLUMNS = ("grasp_center_m", "grasp_axis", "action_center_m", "action_direction",
                "quaternion_xyzw")
DISPLAY_POINTS = 1500


def display_indices(n: int) -> np.ndarray:
    """The (seeded) subset of a cloud's n points shown in figures."""
    return np.sort(np.random.default_rng(0).choice(n, min(n, DISPLAY_POINTS), replace=False))


def content_keys(index: pd.DataFrame) -> list[str]:
    """A key per test tool that is equal for the same scan and mass (SmallArtec's clouds are
    copies of ToolArtec's), so each distinct cloud is processed once."""
    return [f"{hashlib.sha1(Path(r.path).read_bytes()).hexdigest()}|{r.mass_kg}"
            for r in index.itertuples()]


def constant_ratings(toolweb_labels: pd.DataFrame) -> dict[str, int]:
    """Per task, the single rating with the best Metric 1 on ToolWeb's labels."""
    return {task: max((1, 2, 3, 4), key=lambda r: constant_baseline(group.rating, r))
            for task, group in toolweb_labels.groupby("task")}


def train_scw(descriptors: dict[str, np.ndarray], labels: pd.DataFrame, n_ideal: int,
              nu: float, steps: int = 100) -> tuple[ScW, tuple]:
    """One task's ScW model from ToolWeb: an SVM on up to ``n_ideal`` tools rated 4 (first by
    name), and thresholds calibrated on every labelled tool's score."""
    rated = labels.set_index("tool")["rating"]
    tools = sorted(set(descriptors) & set(rated.index))
    ideal = [t for t in tools if rated[t] == 4][:n_ideal]
    if not ideal:
        raise PtoolError("ScW needs at least one ToolWeb tool rated 4 for the task")
    model = ScW(nu=nu).fit([descriptors[t] for t in ideal])
    scores = {t: [model.score(descriptors[t])] for t in tools}
    cal = calibrate_thresholds(scores, {t: int(rated[t]) for t in tools}, steps=steps)
    return model, cal.thresholds


def _assess_one(item: tuple) -> tuple[list[dict], np.ndarray | None, str]:
    """Our rating and pose for every task of one test tool, and its ScW descriptors from the
    segmentation its candidates came from (runs in a worker process). A tool whose cloud cannot
    be assessed is rated 1 for every task; a task whose choice fails is rated 1 alone, with its
    error, and leaves the other tasks' ratings as they are. Returns (rows, descriptors or None,
    the reason ScW could not describe it)."""
    dataset, tool, path, mass_kg, tasks, models_dir, use_given, seed = item
    try:
        cloud = load_cloud(path)
        segments = cloud.segments if use_given else None
        models = {task: load_task_model(task, models_dir) for task in tasks}
        scan = Cloud(cloud.points, cloud.normals)
        cands = candidates(scan, mass_kg, segments, seed, name=tool)
    except PtoolError as exc:
        return ([{"dataset": dataset, "tool": tool, "task": t, "ours": 1, "error": str(exc)}
                 for t in tasks], None, str(exc))
    try:
        descriptors, scw_error = scw_descriptors(scan, cands.labelings[0], seed, tool), ""
    except PtoolError as exc:
        descriptors, scw_error = None, str(exc)
    shown = display_indices(len(cloud))
    rows = []
    for task in tasks:
        try:
            a = choose(cands, models[task], seed)
        except PtoolError as exc:
            rows.append({"dataset": dataset, "tool": tool, "task": task, "ours": 1,
                         "error": str(exc)})
            continue
        d = a.to_dict()
        parts = a.part_labels(len(cloud))[shown]
        rows.append({"dataset": dataset, "tool": tool, "task": task, "ours": a.rating,
                     "value": a.value, "predicted": a.predicted, "std": a.std,
                     "check": a.check, "candidates": a.candidates,
                     "grasp_points": len(a.grasp_indices), "action_points": len(a.action_indices),
                     **{c: d[c] for c in POSE_COLUMNS}, "parts_shown": parts.tolist(),
                     "error": ""})
    return rows, descriptors, scw_error


def assess_test_tools(index: pd.DataFrame, tasks: tuple, models_dir, use_given_segments: bool,
                      seed: int, workers: int = 2) -> tuple[pd.DataFrame, dict, list[str]]:
    """Our predictions for every test tool (``index`` rows of dataset, tool, path, mass_kg) and
    its ScW descriptors, from one segmentation of each distinct cloud.

    A tool that cannot be assessed gets rating 1 (the robot would not pick it) and its error;
    missing or broken models stop the run first. Returns (predictions, descriptors keyed
    (dataset, tool), "dataset/tool: reason" of the tools ScW could not describe).
    """
    for task in tasks:
        load_task_model(task, models_dir)
    keys = content_keys(index)
    first = {key: r for key, r in zip(keys, index.itertuples())}     # one row per distinct cloud
    items = [(r.dataset, r.tool, r.path, r.mass_kg, tuple(tasks), str(models_dir),
              use_given_segments, seed) for r in first.values()]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            results = list(pool.map(_assess_one, items))
    else:
        results = [_assess_one(item) for item in items]
    by_key = dict(zip(first, results))
    rows, descriptors, errors = [], {}, []
    for key, r in zip(keys, index.itertuples()):
        tool_rows, desc, error = by_key[key]
        rows += [row | {"dataset": r.dataset, "tool": r.tool} for row in tool_rows]
        if desc is None:
            errors.append(f"{r.dataset}/{r.tool}: {error}")
        else:
            descriptors[r.dataset, r.tool] = desc
    return pd.DataFrame(rows), descriptors, errors


def scw_ratings(index: pd.DataFrame, test_descriptors: dict, models: dict[str, tuple]) -> pd.DataFrame:
    """ScW ratings of every test tool in ``index`` (rating 1 where it has no descriptor);
    ``models`` task -> (ScW, thresholds)."""
    rows = [{"dataset": r.dataset, "tool": r.tool, "task": task, "scw_score": np.nan, "scw": 1}
            for r in index.itertuples() if (r.dataset, r.tool) not in test_descriptors
            for task in models]
    for key, desc in test_descriptors.items():
        for task, (model, thresholds) in models.items():
            score = model.score(desc)
            rows.append({"dataset": key[0], "tool": key[1], "task": task, "scw_score": score,
                         "scw": int(ratings_from_thresholds([score], thresholds)[0])})
    return pd.DataFrame(rows)
