"""Trial (stop 43, not adopted): the lifting world with a pancake of a real pancake's size.

The authors' pancake is about 9 cm across (spheres on rings of 2 and 4 cm); a real one is about
15 cm, which a spoon or a fork (rated 2) could not carry and a spatula (4) could. Each variant
copies ``ptool`` and ``bench`` into a temporary folder (the repository's ``data`` linked in),
sets the pancake's rings, spokes and mass in the copy's ``ptool/sim/lifting.py``, and runs the
fidelity benchmark there on every ToolWeb p-tool (lifting, trial 0; Dask's workers import the
copy) into ``reports/bench/trials_pancake_<variant>.json``: per-tool and per-category
Spearman against ToolWeb's ratings and each category's mean best value, to compare with
``reports/bench/fidelity.json``. About 3 minutes a variant on 2 cores. From the repository
root, after ``dvc repro``:

    python docs/trials/pancake_size.py wide     # rings 3.5 and 7 cm, 8 spokes, 50 g (rim
                                               # spheres 5.4 cm apart, against 3.1 cm)
    python docs/trials/pancake_size.py dense    # rings 2.5, 5, 7.5 cm, 12 spokes, 100 g
"""
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = {"wide": ("(0.035, 0.07)", "8", "0.05"),
            "dense": ("(0.025, 0.05, 0.075)", "12", "0.1")}
CONSTANTS = ("RING_RADII", "N_SPOKES", "PANCAKE_MASS_KG")


def main():
    name = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for package in ("ptool", "bench"):
            shutil.copytree(ROOT / package, tmp / package)
        (tmp / "data").symlink_to(ROOT / "data")
        world = tmp / "ptool" / "sim" / "lifting.py"
        text = world.read_text()
        for constant, value in zip(CONSTANTS, VARIANTS[name]):
            text, n = re.subn(rf"^{constant} = .*$", f"{constant} = {value}", text, flags=re.M)
            assert n == 1, constant
        world.write_text(text)
        out = ROOT / "reports" / "bench" / f"trials_pancake_{name}.json"
        subprocess.run([sys.executable, "-m", "bench.bench_fidelity", "--tasks", "lifting_pancake",
                        "--out", str(out)], cwd=tmp, check=True)


if __name__ == "__main__":
    main()
