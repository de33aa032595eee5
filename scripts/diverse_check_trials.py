"""Trial (stop 48): a check that always tries both kinds of action part (ToolWeb only, never a
test set).

The 21 numbers of a p-tool do not say whether a part is a closed superquadric or an open
superparaboloid, so the task function cannot tell a mug's bowl-shaped action part from its
handle: of each held-out mug's candidates the scooping world scoops grains only with a
superparaboloid action part, and the two it checks, the best-ranked, scoop none. Here, in each
tool's ``k`` best-ranked candidates (tasks with ``k`` >= 2), when all share one action kind the
``k``-th is replaced by the best-ranked candidate of another kind
(`ptool.assessment.choice.kind_diverse`). Everything else is the validate stage's
(`scripts.other_splits.run_split`); checks the stage did not run are run and kept in
``--work-dir``.

    python -m scripts.diverse_check_trials --fold-seed 0 --work-dir /tmp/div0 --out rows.parquet \\
        --summary reports/validation/trials_diverse_check_seed0.csv
"""
from functools import partial

import ptool  # noqa: F401  (pins the CPU kernels before numpy loads)

from ptool.assessment.choice import chosen_values
from scripts.other_splits import run_split

if __name__ == "__main__":
    run_split(__doc__, chosen_values=partial(chosen_values, diverse=True))
