"""What a trial on the validate stage's folds starts from (ToolWeb only, never a test set): the
stage's parameters, labelled tools, p-tools, folds and the checks its folds ran."""
import argparse
from dataclasses import dataclass, replace
from pathlib import Path

import pandas as pd

from ptool.data.labels import load_labels
from ptool.evaluation.scans import load_scans
from ptool.evaluation.validation import grouped_folds
from ptool.learning.stage import chain_calibration, load_checks
from ptool.pipeline.params import load_params

ROOT = Path(__file__).resolve().parents[1]


def trial_parser(doc: str, work_dir: str = "") -> argparse.ArgumentParser:
    """A parser described by the first line of ``doc``, with the options every trial takes:
    ``--out`` (every held-out rating), ``--summary`` (the printed table) and ``--tasks``;
    and a required ``--work-dir`` described by ``work_dir`` when that is given."""
    parser = argparse.ArgumentParser(description=doc.split("\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="every held-out rating")
    parser.add_argument("--summary", type=Path, help="also write the printed table (csv)")
    parser.add_argument("--tasks", nargs="+", help="default: the validate stage's")
    if work_dir:
        parser.add_argument("--work-dir", type=Path, required=True, help=work_dir)
    return parser


@dataclass(frozen=True)
class FoldInputs:
    """The validate stage's inputs: ``p`` (its params), ``learning`` (the learning stage's),
    ``labels`` (labelled ToolWeb tools with clouds), ``ptools``, ``augmented`` and ``fold_of``
    (tool -> fold)."""
    p: object
    learning: object
    labels: pd.DataFrame
    ptools: pd.DataFrame
    augmented: pd.DataFrame
    fold_of: dict

    def candidate_tables(self) -> dict:
        """The candidates stage's and the kinect_candidates stage's candidate tables (kind ->
        table: ``web``, clean clouds; ``kinect``, simulated Kinect scans)."""
        return {"web": load_scans(ROOT / self.p.candidates_dir)[0],
                "kinect": load_scans(ROOT / self.p.kinect_candidates_dir)[0]}

    def stage_checks(self, task: str, kind: str, table: pd.DataFrame) -> dict:
        """The checks the validate stage ran of ``table``'s rows for ``task`` from clouds of
        ``kind`` (``web`` holds the learning stage's too: the stage started from them), as
        `load_checks` gives them; {} for a kind the stage does not rate."""
        return load_checks(ROOT / self.p.checks_dir / f"{task}_{kind}.parquet", table, self.p.seed)


def fold_inputs(fold_seed: int | None = None) -> FoldInputs:
    """Read the validate stage's inputs as params.yaml names them, its folds split by
    ``fold_seed`` (None: the stage's seed)."""
    p = load_params("validate", ROOT / "params.yaml")
    labels = load_labels(ROOT / p.raw_dir)
    labels = labels[(labels.dataset == "toolweb") & labels.has_cloud & labels.task.isin(p.tasks)]
    return FoldInputs(p, load_params("learning", ROOT / "params.yaml"), labels,
                      pd.read_parquet(ROOT / p.ptools), pd.read_parquet(ROOT / p.augmented),
                      grouped_folds(labels.tool.unique(), p.folds,
                                    p.seed if fold_seed is None else fold_seed))


def calibration_with(thresholds_of):
    """`chain_calibration` (same signature and return) with its thresholds replaced by
    ``thresholds_of(values, ratings, steps)`` of the training tools' (n,) chain values and
    ratings; its other fields, which the folds do not read, are the searched calibration's."""
    def calibration(values, labels, steps=100):
        searched, truth = chain_calibration(values, labels, steps)
        thresholds = thresholds_of(searched.best_values, truth, steps)   # in truth's order
        return replace(searched, thresholds=thresholds), truth
    return calibration
