"""Locate the repository root so notebooks and stages resolve paths the same way."""
from pathlib import Path


def repo_root(start: str | Path | None = None) -> Path:
    """Return the nearest folder at or above ``start`` (default: cwd) holding dvc.yaml.

    Falls back to the folder above the installed ``ptool`` package when no dvc.yaml is
    found, so the package also works from a plain checkout.
    """
    here = Path(start or Path.cwd()).resolve()
    for folder in (here, *here.parents):
        if (folder / "dvc.yaml").is_file():
            return folder
    return Path(__file__).resolve().parent.parent


def default_models_dir() -> Path:
    """The repository's ``models/`` folder (trained task models), where `assess` looks by
    default."""
    return repo_root() / "models"
