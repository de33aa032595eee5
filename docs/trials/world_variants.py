"""Trials of the worlds on the fidelity benchmark (none adopted).

Each variant copies ``ptool`` and ``bench`` into a temporary folder (the repository's ``data``
linked in), replaces lines of one world in the copy (each pattern must match exactly once), and
runs the fidelity benchmark there on every ToolWeb p-tool (its task, trial 0; Dask's workers
import the copy) into ``reports/bench/trials_<variant>.json``: per-tool and per-category
Spearman against ToolWeb's ratings and each category's mean best value, to compare with
``reports/bench/fidelity.json``. About 2-5 minutes a variant on 2 cores. From the repository
root, after ``dvc repro``:

    python docs/trials/world_variants.py pancake_wide      # stop 43
    python docs/trials/world_variants.py pancake_dense     # stop 43
    python docs/trials/world_variants.py cutting_cylinders # stop 44

- ``pancake_*``: the authors' pancake is about 9 cm across (spheres on rings of 2 and 4 cm); a
  real one is about 15 cm, which a spoon or a fork (rated 2) could not carry and a spatula (4)
  could. ``wide``: rings 3.5 and 7 cm, 8 spokes, 50 g (rim spheres 5.4 cm apart, against
  3.1 cm); ``dense``: rings 2.5, 5, 7.5 cm, 12 spokes, 100 g.
- ``cutting_cylinders``: each lasagne column a cylinder over the capsule's height (0.5 mm to
  2.05 cm above the table). A capsule's rounded bottom leaves neighbours 6 mm apart 0.5 mm
  above it, where the tool's lowest point runs, so a thin body could slip between them.
"""
import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CAPSULE = r"p\.GEOM_CAPSULE, radius=SPHERE_R, height=2 \* SPHERE_R"
VARIANTS = {    # variant -> (task, world file, {line pattern: replacement})
    "pancake_wide": ("lifting_pancake", "lifting.py", {
        r"^RING_RADII = .*$": "RING_RADII = (0.035, 0.07)", r"^N_SPOKES = .*$": "N_SPOKES = 8",
        r"^PANCAKE_MASS_KG = .*$": "PANCAKE_MASS_KG = 0.05"}),
    "pancake_dense": ("lifting_pancake", "lifting.py", {
        r"^RING_RADII = .*$": "RING_RADII = (0.025, 0.05, 0.075)",
        r"^N_SPOKES = .*$": "N_SPOKES = 12", r"^PANCAKE_MASS_KG = .*$": "PANCAKE_MASS_KG = 0.1"}),
    "cutting_cylinders": ("cutting_lasagna", "cutting.py", {
        CAPSULE: "p.GEOM_CYLINDER, radius=SPHERE_R, height=4 * SPHERE_R"}),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("variant", choices=sorted(VARIANTS))
    name = parser.parse_args().variant
    task, world_file, replacements = VARIANTS[name]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for package in ("ptool", "bench"):
            shutil.copytree(ROOT / package, tmp / package)
        (tmp / "data").symlink_to(ROOT / "data")
        world = tmp / "ptool" / "sim" / world_file
        text = world.read_text()
        for pattern, value in replacements.items():
            text, n = re.subn(pattern, value, text, flags=re.M)
            if n != 1:
                raise SystemExit(f"{world_file}: {pattern!r} matches {n} lines, not 1")
        world.write_text(text)
        out = ROOT / "reports" / "bench" / f"trials_{name}.json"
        subprocess.run([sys.executable, "-m", "bench.bench_fidelity", "--tasks", task,
                        "--out", str(out)], cwd=tmp, check=True)


if __name__ == "__main__":
    main()
