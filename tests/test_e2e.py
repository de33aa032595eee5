"""The real pipeline, `dvc repro`, on tests/params.smoke.yaml in temporary copies of the repo.

Two runs: one uninterrupted, whose results are then committed as a user would; and one in a
fresh `git clone` of that commit (so it starts from the committed dvc.lock), killed (SIGKILL to
its whole process group, as when a session ends) as soon as its first simulation chunk is on
disk, then run again. The second must resume without redoing finished runs, end with files
identical to the first's, leave the clone exactly as committed and `dvc status` clean.
"""
import filecmp
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest

pytestmark = pytest.mark.e2e
COMPARED = ("reports/tables/*", "reports/metrics/*", "reports/validation/*", "reports/html/*",
            "reports/notebooks/*",
            "reports/learning/*", "data/sim/*.parquet", "data/ptools/*", "data/testsets/**/*",
            "data/learning/*/balanced.parquet")


def project_files(root: Path) -> list[str]:
    """The files git would hand to a fresh clone: tracked plus untracked, not ignored."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                         cwd=root, capture_output=True, text=True, check=True).stdout
    return [f for f in out.splitlines() if (root / f).is_file()]


def smoke_copy(repo_root: Path, folder: Path) -> Path:
    """A copy of the project with the smoke params, no lock and no outputs."""
    copy = folder / "repo"
    for name in project_files(repo_root):
        if name == "dvc.lock" or name.startswith(("reports/", "models/")):
            continue
        (copy / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(repo_root / name, copy / name)
    shutil.copy(copy / "tests" / "params.smoke.yaml", copy / "params.yaml")
    subprocess.run(["git", "init", "-q"], cwd=copy, check=True)
    return copy


@pytest.fixture(scope="module")
def env(mirror, venv_bin):
    return os.environ | {"PATH": f"{venv_bin}{os.pathsep}{os.environ['PATH']}",
                         "PTOOL_DATASETS_MIRROR": str(mirror), "PTOOL_PROGRESS": "0"}


def repro(copy: Path, env: dict) -> None:
    result = subprocess.run(["dvc", "repro"], cwd=copy, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]


def git(folder: Path, *args: str) -> str:
    return subprocess.run(["git", "-c", "user.name=ptool", "-c", "user.email=ptool@localhost",
                           *args], cwd=folder, capture_output=True, text=True, check=True).stdout


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory, repo_root, env):
    """A copy run once, its lock and results committed."""
    copy = smoke_copy(repo_root, tmp_path_factory.mktemp("smoke"))
    repro(copy, env)
    git(copy, "add", "-A")
    git(copy, "commit", "-q", "-m", "smoke results")
    return copy


@pytest.fixture(scope="module")
def resumed_run(tmp_path_factory, smoke_run, env):
    """(clone, {chunk: mtime_ns}) of a fresh clone's run killed after its first simulation
    chunk, then resumed."""
    copy = tmp_path_factory.mktemp("resumed") / "repo"
    git(smoke_run.parent, "clone", "-q", str(smoke_run), str(copy))
    run = subprocess.Popen(["dvc", "repro"], cwd=copy, env=env, start_new_session=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 900
    chunks = []
    while not chunks and run.poll() is None and time.monotonic() < deadline:
        time.sleep(0.2)
        chunks = sorted(copy.glob("data/sim/*/chunk_*.parquet"))
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()
    assert chunks, "the run ended or timed out before writing a simulation chunk"
    finished = {c: c.stat().st_mtime_ns for c in chunks}
    repro(copy, env)
    return copy, finished


def test_every_stage_produced_its_outputs(smoke_run):
    manifest = pd.read_csv(smoke_run / "data/raw/manifest.csv")
    assert {"toolweb", "toolartec"} == set(manifest[manifest.status == "ok"].dataset)
    assert len(pd.read_parquet(smoke_run / "data/ptools/toolweb.parquet")) > 0
    for task in ("hammering_nail", "lifting_pancake", "rolling_dough", "cutting_lasagna",
                 "scooping_grains"):
        assert (smoke_run / f"data/sim/{task}.parquet").is_file()
        assert (smoke_run / f"models/{task}.npz").is_file()
        assert (smoke_run / f"reports/html/06_learning_{task}.html").is_file()
    validation = pd.read_csv(smoke_run / "reports/validation/summary.csv", index_col="task")
    assert "pooled" in validation.index
    figures = validation[["ours", "constant", "random", "physics"]]
    assert figures.apply(lambda c: c.between(0, 1)).all().all()
    from_scans = pd.read_csv(smoke_run / "reports/validation/summary_kinect.csv", index_col="task")
    assert "pooled" in from_scans.index      # held-out tools rated from ToolWeb's Kinect scans
    assert from_scans[["ours", "constant"]].apply(lambda c: c.between(0, 1)).all().all()
    html = (smoke_run / "reports/html/01_datasets.html").read_text()
    assert "Gallery" in html and "image/png" in html


def test_tables_have_every_method_and_dataset(smoke_run, env):
    t1 = pd.read_csv(smoke_run / "reports/tables/table1.csv")
    assert {"ours", "scw", "constant", "random", "random_p05", "paper_ours"} <= set(t1.columns)
    assert set(t1.dataset) == {"toolartec", "smallartec", "toolkinect"}
    assert t1[["ours", "scw", "constant", "random"]].apply(lambda c: c.between(0, 1)).all().all()
    t2 = pd.read_csv(smoke_run / "reports/tables/table2.csv")
    assert "scooping_grains" in set(t2.task)
    predictions = pd.read_csv(smoke_run / "reports/tables/predictions.csv")
    assert predictions.ours.between(1, 4).all()
    assert (smoke_run / "reports/html/index.html").read_text().count("Table I") >= 1
    status = subprocess.run(["dvc", "metrics", "show"], cwd=smoke_run, env=env,
                            capture_output=True, text=True)
    assert status.returncode == 0 and "toolartec" in status.stdout and "ours" in status.stdout


def test_interrupted_run_resumes_without_redoing_finished_runs(resumed_run):
    copy, finished = resumed_run
    for chunk, mtime in finished.items():
        assert chunk.stat().st_mtime_ns == mtime, f"{chunk.name} was simulated again"


def test_two_runs_give_identical_results(smoke_run, resumed_run):
    copy, _ = resumed_run
    for pattern in COMPARED:
        files = sorted(p.relative_to(smoke_run) for p in smoke_run.glob(pattern) if p.is_file())
        assert files, f"nothing to compare in {pattern}"
        for rel in files:
            assert filecmp.cmp(smoke_run / rel, copy / rel, shallow=False), f"{rel} differs"


def test_fresh_clone_reproduces_the_committed_results(resumed_run, env):
    copy, _ = resumed_run
    assert git(copy, "status", "--porcelain") == "", "the run changed committed files"
    status = subprocess.run(["dvc", "status", "--json"], cwd=copy, env=env, capture_output=True,
                            text=True)
    assert status.returncode == 0 and status.stdout.strip() == "{}", status.stdout
