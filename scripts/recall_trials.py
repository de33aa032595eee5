"""Trial (stop 48): the chain's thresholds with a floor on each rating's in-sample recall
(ToolWeb only, never a test set).

Each fold's chain thresholds maximise Metric 1 over the training tools' chain values
(`ptool.learning.stage.chain_calibration`), and on the folds from clean clouds they rate few
held-out tools 3 or 4 correctly (Table III's goal is every rating's accuracy above 0.25). Here
the search keeps only triples that rate at least ``--min-recall`` of the training tools of each
rating with that rating (`calibrate_thresholds(min_recall=...)`). Everything else is the
validate stage's (`scripts.other_splits.rate_split`). Besides the Metric 1 table, the share of
held-out tools of each true rating rated exactly that (an unassessed tool as 1) is written per
kind of cloud to ``--accuracy``.

    python -m scripts.recall_trials --min-recall 0.5 --fold-seed 0 --work-dir /tmp/rec0 \\
        --out rows.parquet --summary reports/validation/trials_recall50_seed0.csv \\
        --accuracy reports/validation/trials_recall50_accuracy_seed0.csv
"""
from functools import partial
from pathlib import Path

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)
import pandas as pd

from ptool.evaluation.tables import rating_accuracy
from ptool.learning.calibration import calibrate_thresholds
from scripts.other_splits import rate_split, split_parser
from scripts.trial_inputs import calibration_with, fold_inputs


def recall_thresholds(values, ratings, steps, min_recall: float) -> tuple[float, float, float]:
    """The searched thresholds of the (n,) training ``values`` and their ``ratings`` (1-4)
    among triples whose in-sample recall of every rating is at least ``min_recall``."""
    return calibrate_thresholds([[v] for v in values], ratings, steps=steps,
                                min_recall=min_recall).thresholds


def kind_accuracy(rows: pd.DataFrame) -> pd.DataFrame:
    """Per kind of cloud, `rating_accuracy` of ``ours`` over every task and fold of ``rows``:
    one row per kind, columns the true ratings 1-4."""
    return pd.DataFrame({kind: rating_accuracy(group, ["ours"]).ours
                         for kind, group in rows.groupby("kind")}).T.round(4).rename_axis(
        index="kind", columns=None)


if __name__ == "__main__":
    parser = split_parser(__doc__)
    parser.add_argument("--min-recall", type=float, required=True,
                        help="least in-sample recall of each rating (0-1)")
    parser.add_argument("--accuracy", type=Path, help="also write each rating's accuracy (csv)")
    args = parser.parse_args()
    thresholds_of = partial(recall_thresholds, min_recall=args.min_recall)
    rows = rate_split(args, fold_inputs(args.fold_seed),
                      chain_calibration=calibration_with(thresholds_of))
    accuracy = kind_accuracy(rows)
    print(accuracy.to_string())
    if args.accuracy:
        accuracy.to_csv(args.accuracy)
