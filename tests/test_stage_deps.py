"""Each dvc.yaml stage declares the ptool code it runs, and nothing forces a stage to re-run
for code it does not use."""
import json
from pathlib import Path

import pytest
import yaml

from ptool.sources import imported_modules, module_sources

ROOT = Path(__file__).resolve().parent.parent
RUNNER = "ptool.pipeline.runner"     # every stage's command runs its notebook through it


def closure(roots: set[str]) -> set[Path]:
    """Files (relative to the repository) of every module ``roots`` run."""
    return {path.resolve().relative_to(ROOT) for path in module_sources(roots).values()}


def notebook_modules(notebook: Path) -> set[str]:
    cells = json.loads(notebook.read_text())["cells"]
    code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    return imported_modules(code, "")


def stages() -> dict[str, dict]:
    pipeline = yaml.safe_load((ROOT / "dvc.yaml").read_text())
    return {name: stage.get("do", stage) for name, stage in pipeline["stages"].items()}


@pytest.mark.parametrize("name", sorted(stages()))
def test_declared_code_covers_every_module_the_stage_runs(name):
    stage = stages()[name]
    notebook = ROOT / next(d for d in stage["deps"] if d.endswith(".ipynb"))
    needed = closure(notebook_modules(notebook) | {RUNNER})
    declared = [Path(d) for d in stage["deps"] if d.startswith("ptool")
                and (d.endswith(".py") or any((ROOT / d).rglob("*.py")))]  # not package data
    missing = sorted(str(f) for f in needed
                     if not any(f == d or d in f.parents for d in declared))
    assert not missing, f"stage {name} runs code it does not declare: {missing}"
    unused = sorted(str(d) for d in declared
                    if not any(f == d or d in f.parents for f in needed))
    assert not unused, f"stage {name} declares code it never runs: {unused}"


def declaring(path: str) -> set[str]:
    """The stages that declare ``path`` (or a folder holding it)."""
    return {name for name, stage in stages().items()
            if any(Path(d) == Path(path) or Path(d) in Path(path).parents for d in stage["deps"])}


def test_a_change_to_learning_code_reaches_only_the_stages_that_learn_or_assess():
    assert declaring("ptool/learning/gp.py") == {"learning", "validate", "evaluate"}


def test_a_world_reaches_the_stages_that_simulate_or_check_but_not_the_candidates():
    assert declaring("ptool/sim/scooping.py") == {"simulate", "learning", "validate", "evaluate"}


def test_a_change_to_calibration_reaches_no_simulation():
    assert not declaring("ptool/learning/calibration.py") & {"simulate", "datasets", "ptools",
                                                             "testsets", "augment"}


def test_a_change_to_the_validation_reaches_the_validate_stage_alone():
    assert declaring("ptool/evaluation/validation.py") == {"validate"}


def test_dvc_hashes_chunks_and_not_their_manifests():
    """`.dvcignore`, read by DVC itself, leaves the chunk folders' manifests (which fingerprint
    the code) out of the simulate and learning stages' output hashes and keeps every chunk and
    table in them; the folders are those params.yaml names."""
    from dvc.repo import Repo

    from ptool.pipeline.params import load_params

    ignored = Repo(str(ROOT)).dvcignore.is_ignored_file
    sim = load_params("simulate", ROOT / "params.yaml").out_dir
    learning = load_params("learning", ROOT / "params.yaml").out_dir
    folders = [f"{sim}/hammering_nail", f"{learning}/rolling_dough/first",
               f"{learning}/rolling_dough/balanced"]
    assert all(ignored(str(ROOT / folder / "manifest.json")) for folder in folders)
    kept = [f"{folder}/chunk_00000.parquet" for folder in folders] + [
        f"{sim}/hammering_nail.parquet", f"{learning}/rolling_dough/checks.parquet",
        f"{learning}/rolling_dough/balanced.parquet", "data/raw/manifest.csv"]
    assert not any(ignored(str(ROOT / path)) for path in kept)
