"""Pin numpy's and OpenBLAS's CPU kernels, so that x86-64 machines use the same ones.

numpy and OpenBLAS each pick SIMD kernels for the CPU they run on (numpy's AVX-512 ones for
exp, log and power where the CPU has AVX-512; OpenBLAS's SkylakeX ones on an AVX-512 CPU, Zen
ones on an older AMD). Kernels of different widths round differently, and the superquadric fits
turn a last-bit difference into other p-tools (`docs/results.md`, "The CPU pin"). `pin` keeps
both at the x86-64-v3 level (AVX2 and FMA) through the environment variables each library reads
once, when it loads. ``import ptool`` runs it, so importing ptool before numpy pins the process
and every process it starts (notebook kernels, worker pools); ``ptool pinned COMMAND ...`` runs
a command that loads numpy itself (a Dask worker) pinned. Values a user has set are kept (an
empty one too); other CPUs (no AVX2, ARM, or one whose flags cannot be read) are left alone.
"""
import os
import platform
import sys
import warnings
from pathlib import Path

# numpy's dispatch targets above x86-64-v3 (numpy 2.4), and OpenBLAS's AVX2 kernels.
PINNED = {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
          "OPENBLAS_CORETYPE": "Haswell"}
CPUINFO = Path("/proc/cpuinfo")


def flags(cpuinfo: Path = CPUINFO) -> set[str]:
    """The CPU's feature flags (``avx2``, ``avx512f``, ...); empty where ``cpuinfo`` cannot be
    read."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return set()
    return next((set(line.split(":", 1)[1].split()) for line in text.splitlines()
                 if line.startswith("flags")), set())


def has_avx2(cpuinfo: Path = CPUINFO) -> bool:
    """Whether this x86-64 CPU has AVX2 and FMA (False where ``cpuinfo`` cannot be read)."""
    return {"avx2", "fma"} <= flags(cpuinfo)


def active_kernels() -> dict[str, list[str]]:
    """The kernels this process uses: numpy's dispatch targets and OpenBLAS's core types."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    from threadpoolctl import threadpool_info

    return {"numpy": [t for t in __cpu_dispatch__ if __cpu_features__[t]],
            "openblas": sorted({i["architecture"] for i in threadpool_info()
                                if i["internal_api"] == "openblas"})}


def pin(environ=os.environ, machine: str | None = None, cpuinfo: Path = CPUINFO) -> None:
    """Set `PINNED` in ``environ`` where unset, on an x86-64 CPU with AVX2.

    Warns when numpy is already loaded without the pin, since it then keeps its own kernels.
    """
    unset = [name for name in PINNED if name not in environ]
    if not unset or (machine or platform.machine()) != "x86_64" or not has_avx2(cpuinfo):
        return  # a process started pinned reads no cpuinfo
    for name in unset:
        environ[name] = PINNED[name]
    if unset and "numpy" in sys.modules:
        warnings.warn("numpy was imported before ptool, so its CPU kernels are not pinned and "
                      "figures may differ from other machines'; import "
                      f"ptool first or set {', '.join(f'{n}={PINNED[n]!r}' for n in unset)}",
                      RuntimeWarning, stacklevel=2)
