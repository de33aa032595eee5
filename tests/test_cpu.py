"""The CPU-kernel pin: what it sets, when it stays out, that numpy and OpenBLAS obey it, and that
fits come out bit for bit as in the committed run."""
import gzip
import json
import os
import subprocess
import sys

import pytest

from ptool import cpu
from ptool.geometry.extraction import extract_ptools
from ptool.io import load_cloud

ON_X86_V3 = os.uname().machine == "x86_64" and cpu.has_avx2()


def _unpinned_environ():
    return {k: v for k, v in os.environ.items() if k not in cpu.PINNED}


def _cpuinfo(tmp_path, flags):
    path = tmp_path / "cpuinfo"
    path.write_text(f"processor\t: 0\nflags\t\t: {flags}\n")
    return path


@pytest.mark.filterwarnings("ignore:numpy was imported before ptool")  # numpy is loaded here
def test_pin_sets_unset_variables_and_keeps_the_users(tmp_path):
    environ = {"OPENBLAS_CORETYPE": "Zen"}
    cpu.pin(environ, machine="x86_64", cpuinfo=_cpuinfo(tmp_path, "sse2 avx avx2 fma"))
    assert environ == {"OPENBLAS_CORETYPE": "Zen",
                       "NPY_DISABLE_CPU_FEATURES": cpu.PINNED["NPY_DISABLE_CPU_FEATURES"]}


@pytest.mark.parametrize("machine, flags", [("aarch64", "avx2 fma"), ("x86_64", "sse2 avx"),
                                            ("x86_64", "avx2")])
def test_pin_leaves_other_cpus_alone(tmp_path, machine, flags):
    environ = {}
    cpu.pin(environ, machine=machine, cpuinfo=_cpuinfo(tmp_path, flags))
    assert environ == {}


def test_pin_warns_when_numpy_was_loaded_first(tmp_path):
    import numpy  # noqa: F401  loaded already; the pin can no longer reach it
    with pytest.warns(RuntimeWarning, match="import ptool first"):
        cpu.pin({}, machine="x86_64", cpuinfo=_cpuinfo(tmp_path, "avx2 fma"))


def test_unreadable_cpuinfo_is_left_alone(tmp_path):
    assert not cpu.has_avx2(tmp_path / "missing")


@pytest.mark.skipif(os.uname().machine != "x86_64", reason="numpy's x86 dispatch targets")
def test_pin_names_every_dispatch_target_above_x86_64_v3():
    """numpy does not cascade a disabled target to those above it, so the list must be whole."""
    from numpy._core._multiarray_umath import __cpu_dispatch__

    assert set(cpu.PINNED["NPY_DISABLE_CPU_FEATURES"].split()) == set(__cpu_dispatch__) - {"X86_V3"}


@pytest.mark.skipif(not ON_X86_V3, reason="the pin applies to x86-64 CPUs with AVX2")
def test_importing_ptool_first_pins_numpy_and_openblas():
    code = "import ptool, numpy, scipy.linalg, json; print(json.dumps(ptool.cpu.active_kernels()))"
    out = subprocess.run([sys.executable, "-c", code], env=_unpinned_environ(),
                         capture_output=True, text=True, check=True).stdout
    active = json.loads(out)
    assert active["numpy"] == ["X86_V3"]  # no dispatch target above x86-64-v3 is used
    assert active["openblas"] and set(active["openblas"]) == {"Haswell"}


@pytest.mark.skipif(not ON_X86_V3, reason="the pin applies to x86-64 CPUs with AVX2")
def test_ptool_pinned_runs_a_command_pinned(venv_bin):
    out = subprocess.run([str(venv_bin / "ptool"), "pinned", sys.executable, "-c",
                          "import os; print(os.environ['OPENBLAS_CORETYPE'])"],
                         env=_unpinned_environ(), capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == cpu.PINNED["OPENBLAS_CORETYPE"]


@pytest.mark.parametrize("argv, message", [([], "needs a command"), (["--"], "needs a command"),
                                           (["no-such-command-here"], "cannot run")])
def test_ptool_pinned_refuses_what_it_cannot_run(venv_bin, argv, message):
    result = subprocess.run([str(venv_bin / "ptool"), "pinned", *argv], capture_output=True,
                            text=True)
    assert result.returncode == 2 and message in result.stderr


@pytest.mark.skipif(not ON_X86_V3, reason="the pin applies to x86-64 CPUs with AVX2")
@pytest.mark.parametrize("name", ["mug_1_3dwh", "chineseknife_2_3dwh"])
def test_fits_are_the_committed_runs_bit_for_bit(mirror, repo_root, tmp_path, name):
    """Unpinned on an AVX-512 AMD EPYC, both clouds' values differ from these (by up to 0.39)."""
    fits = json.loads((repo_root / "tests" / "committed_fits.json").read_text())
    committed = fits["clouds"][name]
    path = tmp_path / f"{name}.ply"
    path.write_bytes(gzip.decompress((mirror / "toolweb" / f"{name}.ply.gz").read_bytes()))
    table = extract_ptools(load_cloud(path), mass_kg=committed["mass_kg"], seed=0, name=name).table
    for column, values in committed["columns"].items():
        assert table[column].tolist() == values, (
            f"{column}: the fits differ from the committed run's; if the code did not change, "
            "the CPU's numpy or OpenBLAS kernels (or libm) do: docs/results.md, 'The CPU pin'")
