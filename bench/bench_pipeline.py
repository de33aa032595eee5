"""Wall time of every pipeline stage: the smoke profile (run here, in a temporary copy) and,
when present, the paper-scale run (times `make repro` recorded in reports/bench/stages/paper/).

Writes reports/bench/pipeline.json.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAPER_TIMES = ROOT / "reports" / "bench" / "stages" / "paper"


def collect(folder: Path) -> dict:
    """Stage wall times recorded by the notebook runner: {stage: seconds}."""
    records = [json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))]
    return {r["stage"]: r["wall_s"] for r in records}


def smoke_times() -> dict:
    """Run the smoke profile end to end in a temporary copy; return its stage times."""
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "repo"
        for name in files:
            if (ROOT / name).is_file() and name != "dvc.lock" and not name.startswith(("reports/", "models/")):
                (copy / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(ROOT / name, copy / name)
        shutil.copy(copy / "tests" / "params.smoke.yaml", copy / "params.yaml")
        subprocess.run(["git", "init", "-q"], cwd=copy, check=True)
        mirror = os.environ.get("PTOOL_DATASETS_MIRROR", str(ROOT.parent / "shared" / "datasets"))
        env = os.environ | {"PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
                            "PTOOL_DATASETS_MIRROR": mirror, "PTOOL_PROGRESS": "0",
                            "PTOOL_STAGE_TIMES": str(copy / "times")}
        start = time.perf_counter()
        subprocess.run(["dvc", "repro"], cwd=copy, env=env, check=True, capture_output=True)
        total = time.perf_counter() - start
        return {"stages": collect(copy / "times"), "total_s": round(total, 1)}


def main() -> None:
    result = {"cpus": os.cpu_count(), "load_average_at_start": os.getloadavg(),
              "smoke": smoke_times()}
    if PAPER_TIMES.is_dir():
        stages = collect(PAPER_TIMES)
        result["paper"] = {"stages": stages, "total_s": round(sum(stages.values()), 1)}
    out = ROOT / "reports" / "bench" / "pipeline.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
