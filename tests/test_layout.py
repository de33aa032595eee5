"""The house's rules: imports run one way between subpackages, and the public names work
without loading the whole package."""
import subprocess
import sys
from pathlib import Path

import pytest

import ptool
from ptool.sources import imported_modules, module_sources
from test_stage_deps import ROOT

CORE = {"cpu", "errors", "tasks", "io", "paths", "progress", "sources"}
# subpackage -> what it may import (besides itself and the core)
ALLOWED = {
    "geometry": set(),
    "data": {"geometry"},
    "sim": {"geometry"},
    "learning": {"sim", "geometry"},
    "assessment": {"learning", "sim", "geometry"},
    "evaluation": {"assessment", "learning", "sim", "geometry", "data"},
    "reporting": {"sim", "geometry", "data"},
    "pipeline": set(),
}


def layer(module: str) -> str:
    part = module.split(".")[1] if "." in module else ""
    return "core" if part.removesuffix(".py") in CORE else part


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_imports_run_one_way(package):
    for path in sorted((ROOT / "ptool" / package).rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        here = ".".join(parts[:-1])  # the package relative imports start from
        for name in imported_modules(path.read_text(), here):
            if not name.startswith("ptool.") or name not in module_sources({name}):
                continue
            target = layer(name)
            assert target in {"core", package, ""} | ALLOWED[package], \
                f"{path.relative_to(ROOT)} imports {name}"


def test_core_imports_only_the_core():
    for name in CORE:
        path = ROOT / "ptool" / f"{name}.py"
        modules = {m for m in imported_modules(path.read_text(), "ptool")
                   if m.startswith("ptool.") and m in module_sources({m})}
        assert {layer(m) for m in modules} <= {"core"}, name


def test_public_names_are_importable():
    for name in ptool.__all__:
        assert getattr(ptool, name) is not None
    assert ptool.assess.__module__ == "ptool.assessment.assess"
    with pytest.raises(AttributeError):
        ptool.no_such_name


def test_importing_geometry_loads_nothing_above_it():
    code = ("import sys, ptool.geometry.extraction; "
            "print(sorted({m.split('.')[1] for m in sys.modules if m.startswith('ptool.')}))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    assert set(eval(out)) <= {"geometry", "cpu", "errors", "io"}, out


@pytest.mark.parametrize("script", sorted(p.stem for p in (ROOT / "bench").glob("bench_*.py")))
def test_benchmarks_run_their_imports(script):
    """Every benchmark's imports, its functions' included, name modules that exist."""
    import importlib

    path = ROOT / "bench" / f"{script}.py"
    for name in imported_modules(path.read_text(), "bench"):
        if name.startswith("ptool.") and name not in module_sources({name}):
            module, _, attribute = name.rpartition(".")
            assert hasattr(importlib.import_module(module), attribute), f"{script}: {name}"
