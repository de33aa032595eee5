"""Shared fixtures: the repository root, the mirror, and the venv's command folder."""
import os
import sys
from pathlib import Path

import pytest

import ptool  # noqa: F401  before anything loads numpy: pins its CPU kernels (ptool.cpu)

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session", autouse=True)
def gp_cache(tmp_path_factory):
    """Task-function factors cached in a temporary folder, not the user's ~/.cache."""
    os.environ["PTOOL_CACHE_DIR"] = str(tmp_path_factory.mktemp("gp-cache"))


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def mirror() -> Path:
    """The local datasets mirror ($PTOOL_DATASETS_MIRROR, else ../shared/datasets)."""
    folder = Path(os.environ.get("PTOOL_DATASETS_MIRROR", ROOT.parent / "shared" / "datasets"))
    if not folder.is_dir():
        pytest.skip(f"no datasets mirror at {folder}")
    return folder.resolve()


@pytest.fixture(scope="session")
def venv_bin() -> Path:
    """The folder holding this interpreter's console scripts (ptool, dvc)."""
    return Path(sys.executable).parent
