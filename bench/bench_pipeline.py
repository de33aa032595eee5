"""Wall time of every pipeline stage, per profile, in reports/bench/pipeline.json.

``python -m bench.bench_pipeline [PROFILE]`` runs the pipeline end to end in a temporary copy
of the repository with the profile's params: ``smoke`` (tests/params.smoke.yaml, the default
and what `make bench` runs) or ``quick`` (bench/params.quick.yaml: every tool, fewer
simulations). The quick profile's tables, metrics and index page are kept in
reports/profiles/quick/. The paper-scale times are those `make repro` records in
reports/bench/stages/paper/; ``python -m bench.bench_pipeline paper`` only collects them.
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
PROFILES = {"smoke": ROOT / "tests" / "params.smoke.yaml", "quick": ROOT / "bench" / "params.quick.yaml"}
PAPER_TIMES = ROOT / "reports" / "bench" / "stages" / "paper"
KEPT = ("reports/tables", "reports/metrics", "reports/learning", "reports/html")


def collect(folder: Path) -> dict:
    """Stage wall times recorded by the notebook runner: {stage: seconds}."""
    records = [json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))]
    return {r["stage"]: r["wall_s"] for r in records}


def project_copy(folder: Path, params: Path) -> Path:
    """The project's files (as a fresh clone has them, minus results) with ``params``."""
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    copy = folder / "repo"
    for name in files:
        if (ROOT / name).is_file() and name != "dvc.lock" and not name.startswith(("reports/", "models/")):
            (copy / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, copy / name)
    shutil.copy(params, copy / "params.yaml")
    subprocess.run(["git", "init", "-q"], cwd=copy, check=True)
    return copy


def run_profile(name: str) -> dict:
    """Run one profile end to end; return its stage times (and keep quick's results)."""
    with tempfile.TemporaryDirectory() as tmp:
        copy = project_copy(Path(tmp), PROFILES[name])
        mirror = os.environ.get("PTOOL_DATASETS_MIRROR", str(ROOT.parent / "shared" / "datasets"))
        env = os.environ | {"PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
                            "PTOOL_DATASETS_MIRROR": mirror, "PTOOL_STAGE_TIMES": str(copy / "times")}
        start = time.perf_counter()
        subprocess.run(["dvc", "repro"], cwd=copy, env=env, check=True)
        total = time.perf_counter() - start
        if name != "smoke":
            kept = ROOT / "reports" / "profiles" / name
            shutil.rmtree(kept, ignore_errors=True)
            for item in KEPT:
                target = kept / Path(item).name
                (shutil.copytree if (copy / item).is_dir() else shutil.copy2)(copy / item, target)
        return {"stages": collect(copy / "times"), "total_s": round(total, 1)}


def main(profile: str = "smoke") -> None:
    if profile not in (*PROFILES, "paper"):
        sys.exit(f"bench_pipeline: unknown profile '{profile}' (known: {', '.join(PROFILES)}, paper)")
    out = ROOT / "reports" / "bench" / "pipeline.json"
    result = json.loads(out.read_text()) if out.is_file() else {}
    if profile != "paper":
        result[profile] = {"cpus": os.cpu_count(), "load_average_at_start": os.getloadavg(),
                           **run_profile(profile)}
    if PAPER_TIMES.is_dir():
        stages = collect(PAPER_TIMES)
        result["paper"] = {"stages": stages, "total_s": round(sum(stages.values()), 1)}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result.get(profile), indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:2])
