"""Benchmark: reading the datasets' PLY files, ptool's ASCII path against plyfile's.

Run from the repository root, after the datasets stage (it reads ``data/raw``)::

    python -m bench.bench_io            # every PLY file under data/raw
    python -m bench.bench_io --quick    # every tenth

For each file: the wall time of `ptool.io._ascii_ply` (None when the file is not one it reads:
binary or unusual files, which plyfile reads) and of `ptool.io._plyfile_ply`, and whether the
two give the same vertex table, byte for byte, and the same triangles. Results go to
reports/bench/io.json.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RAW = ROOT / "data" / "raw"
OUT = ROOT / "reports" / "bench" / "io.json"


def _timed(read, path: Path):
    start = time.perf_counter()
    out = read(path)
    return out, time.perf_counter() - start


def _same(a, b) -> bool:
    (va, fa), (vb, fb) = a, b
    faces = (fa is None and fb is None) or (
        fa is not None and fb is not None and fa.dtype == fb.dtype and np.array_equal(fa, fb))
    return va.dtype == vb.dtype and va.tobytes() == vb.tobytes() and faces


def measure(paths: list[Path]) -> dict:
    """Totals over ``paths``: files each reader read, seconds each took, files read the same."""
    from ptool.io import _ascii_ply, _plyfile_ply

    ours_s = plyfile_s = 0.0
    ascii_files = same = 0
    for path in paths:
        ours, t_ours = _timed(_ascii_ply, path)
        theirs, t_theirs = _timed(_plyfile_ply, path)
        if ours is None:
            continue
        ascii_files += 1
        ours_s += t_ours
        plyfile_s += t_theirs
        same += _same(ours, theirs)
    return {"files": len(paths), "ascii_files": ascii_files, "identical": same,
            "ascii_s": round(ours_s, 2), "plyfile_s_on_them": round(plyfile_s, 2),
            "speedup": round(plyfile_s / ours_s, 1) if ours_s else None}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="every tenth file only")
    args = parser.parse_args(argv or [])
    paths = sorted(RAW.rglob("*.ply"))
    if not paths:
        raise SystemExit(f"bench_io: no PLY files under {RAW}; run the datasets stage first")
    if args.quick:
        paths = paths[::10]
    result = measure(paths) | {"load_average": os.getloadavg()[0], "machine": platform.machine(),
                               "quick": args.quick}
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main(sys.argv[1:])
