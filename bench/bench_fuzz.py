"""The fuzz test (tests/test_fuzz.py) at ``SCALE`` times its normal number of cases (3650).

Runs it in a subprocess (``PTOOL_FUZZ_SCALE``), counts the cases each target tried and whether
every one kept the contract, and writes reports/bench/fuzz.json.
"""
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCALE = 5


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        counts = Path(tmp) / "counts.json"
        env = os.environ | {"PTOOL_FUZZ_SCALE": str(SCALE), "PTOOL_FUZZ_COUNTS": str(counts),
                            "PYTHONPATH": str(ROOT)}
        start, load = time.perf_counter(), os.getloadavg()
        run = subprocess.run([sys.executable, "-m", "pytest", "tests/test_fuzz.py", "-q",
                              "-p", "no:cacheprovider"], cwd=ROOT, env=env, capture_output=True,
                             text=True)
        wall = time.perf_counter() - start
        tried = json.loads(counts.read_text()) if counts.is_file() else {}
    report = {"scale": SCALE, "cases_tried": tried, "total_cases": sum(tried.values()),
              "all_kept_the_contract": run.returncode == 0, "wall_s": round(wall, 1),
              "cpus": os.cpu_count(), "load_average_start": load, "load_average_end": os.getloadavg(),
              "pytest_returncode": run.returncode}
    out = ROOT / "reports" / "bench" / "fuzz.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps(report, indent=1))
    if run.returncode != 0:
        print(run.stdout[-5000:], file=sys.stderr)


if __name__ == "__main__":
    main()
