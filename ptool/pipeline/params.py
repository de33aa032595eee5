"""Read one section of params.yaml into a frozen dataclass, so a notebook shows what it used."""
from dataclasses import make_dataclass
from pathlib import Path

import yaml

from ptool.errors import PtoolError
from ptool.paths import repo_root


def read_params(params_file: str | Path = "params.yaml") -> dict:
    """Load the whole params file (path relative to the repository root) as a dict."""
    path = repo_root() / params_file
    if not path.is_file():
        raise PtoolError(f"{path}: params file not found")
    with open(path) as fh:
        params = yaml.safe_load(fh) or {}
    if not isinstance(params, dict):
        raise PtoolError(f"{path}: expected a mapping of sections, got {type(params).__name__}")
    return params


def load_params(section: str, params_file: str | Path = "params.yaml"):
    """Return ``section`` of the params file as an instance of a frozen dataclass.

    The dataclass is named after the section (``datasets`` -> ``DatasetsParams``) and has one
    field per key, so ``display(p)`` in a notebook prints every value used.
    """
    params = read_params(params_file)
    if section not in params or not isinstance(params[section], dict):
        raise PtoolError(f"{params_file}: no section '{section}'")
    values = params[section]
    name = "".join(part.capitalize() for part in section.split("_")) + "Params"
    cls = make_dataclass(name, list(values), frozen=True)
    return cls(**values)
