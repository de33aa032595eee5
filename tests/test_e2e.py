"""The real pipeline, `dvc repro`, on tests/params.smoke.yaml in a temporary copy of the repo."""
import os
import shutil
import subprocess

import pandas as pd
import pytest

pytestmark = pytest.mark.e2e


def project_files(root):
    """The files git would hand to a fresh clone: tracked plus untracked, not ignored."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                         cwd=root, capture_output=True, text=True, check=True).stdout
    return [f for f in out.splitlines() if (root / f).is_file()]


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory, repo_root, mirror, venv_bin):
    copy = tmp_path_factory.mktemp("smoke") / "repo"
    for name in project_files(repo_root):
        (copy / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(repo_root / name, copy / name)
    shutil.copy(copy / "tests" / "params.smoke.yaml", copy / "params.yaml")
    env = os.environ | {"PATH": f"{venv_bin}{os.pathsep}{os.environ['PATH']}",
                        "PTOOL_DATASETS_MIRROR": str(mirror), "PTOOL_PROGRESS": "0"}
    subprocess.run(["git", "init", "-q"], cwd=copy, check=True)
    result = subprocess.run([str(venv_bin / "dvc"), "repro"], cwd=copy, env=env,
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return copy


def test_datasets_stage(smoke_run):
    manifest = pd.read_csv(smoke_run / "data/raw/manifest.csv")
    ok = manifest[manifest.status == "ok"]
    assert {"toolweb", "toolartec"} == set(ok.dataset)
    assert (smoke_run / "data/raw/toolweb/hammer_1_3dwh.ply").is_file()
    assert (smoke_run / "data/raw/toolartec/groundtruth_cutting_lasagna.csv").is_file()
    html = (smoke_run / "reports/html/01_datasets.html").read_text()
    assert "Gallery" in html and "image/png" in html
