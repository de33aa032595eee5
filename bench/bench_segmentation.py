"""Benchmark: automatic segmentation, ingest and p-tools per test cloud.

Run from the repository root (after the datasets stage)::

    python -m bench.bench_segmentation            # every segmented ToolWeb cloud
    python -m bench.bench_segmentation --quick    # every 4th ToolWeb cloud, 5 ToolArtec scans

Measures

- agreement of `ptool.geometry.segmentation.segment_cloud` with the authors' ToolWeb segmentation
  (the 88 clouds with a ``segm`` property): adjusted Rand index of the first (best-ranked)
  segmentation and of the best one returned (oracle), and the share of tools whose part count
  matches; normals from the file, else from its faces;
- wall-clock time to ingest one model (`ptool.data.ingest.ingest`, 5000 points): a synthetic
  hammer in millimetres and ToolWeb's hammer_4 mesh;
- time to segment each ToolArtec scan (the scans' own normals), parts found;
- p-tools per ToolArtec and per simulated ToolKinect cloud (`ptool.geometry.extraction.extract_ptools`
  on the best segmentation), when the extraction module is present.

Results go to reports/bench/segmentation.json with the machine's load average beside the
timings (the machine is shared) and CPU seconds (``time.process_time``) beside wall-clock.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "reports" / "bench" / "segmentation.json"


def _toolweb_agreement(raw: Path, step: int) -> dict:
    from sklearn.metrics import adjusted_rand_score

    from ptool.io import load_cloud
    from ptool.geometry.segmentation import estimate_normals, segment_cloud

    rows = []
    for path in sorted((raw / "toolweb").glob("*.ply"))[::step]:
        cloud = load_cloud(path)
        if cloud.segments is None:
            continue
        normals = cloud.normals if cloud.normals is not None else estimate_normals(cloud.points, cloud.faces)
        t, c = time.perf_counter(), time.process_time()
        segs = segment_cloud(cloud.points, normals, seed=0)
        seconds, cpu = time.perf_counter() - t, time.process_time() - c
        aris = [adjusted_rand_score(cloud.segments, s.labels) for s in segs]
        rows.append({"tool": path.stem.lower(), "true_parts": int(len(np.unique(cloud.segments))),
                     "found_parts": segs[0].n_segments, "ari": float(aris[0]),
                     "oracle_ari": float(max(aris)), "n_segmentations": len(segs),
                     "error_m": float(segs[0].error), "seconds": round(seconds, 3),
                     "cpu_seconds": round(cpu, 3)})
        print(f"  {rows[-1]['tool']:<24} parts {rows[-1]['true_parts']}/{rows[-1]['found_parts']}"
              f" ARI {aris[0]:.2f}", file=sys.stderr)
    ari = np.array([r["ari"] for r in rows])
    return {"n_clouds": len(rows), "mean_ari": float(ari.mean()),
            "median_ari": float(np.median(ari)),
            "mean_oracle_ari": float(np.mean([r["oracle_ari"] for r in rows])),
            "part_count_agreement": float(np.mean([r["true_parts"] == r["found_parts"] for r in rows])),
            "mean_seconds": float(np.mean([r["seconds"] for r in rows])),
            "mean_cpu_seconds": float(np.mean([r["cpu_seconds"] for r in rows])),
            "per_tool": rows}


def _ingest_times(raw: Path) -> dict:
    import open3d as o3d

    from ptool.data.ingest import ingest

    handle = o3d.geometry.TriangleMesh.create_box(25, 25, 300)
    handle.translate((-12.5, -12.5, 0))
    head = o3d.geometry.TriangleMesh.create_box(30, 110, 35)
    head.translate((-15, -55, 300))
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        synthetic = Path(tmp) / "hammer_mm.obj"
        o3d.io.write_triangle_mesh(str(synthetic), handle + head)
        models = [("synthetic_hammer_mm", synthetic)]
        if (raw / "toolweb" / "hammer_4_3dwh.ply").is_file():
            models.append(("toolweb_hammer_4", raw / "toolweb" / "hammer_4_3dwh.ply"))
        for name, path in models:
            t, c = time.perf_counter(), time.process_time()
            result = ingest(path, "hammer", out=Path(tmp) / f"{name}.ply", n_points=5000, seed=0)
            out[name] = {"seconds": round(time.perf_counter() - t, 3),
                         "cpu_seconds": round(time.process_time() - c, 3), "unit": result.unit,
                         "size_m": round(result.size_m, 4), "n_segments": result.n_segments,
                         "n_faces": int(len(result.cloud.faces))}
    return out


def _artec_segmentation(raw: Path, limit: int | None) -> tuple[dict, dict]:
    from ptool.io import load_cloud
    from ptool.geometry.segmentation import estimate_normals, segment_cloud

    rows, best = [], {}
    for path in sorted((raw / "toolartec").glob("*.ply"))[:limit]:
        cloud = load_cloud(path)
        normals = cloud.normals if cloud.normals is not None else estimate_normals(cloud.points, cloud.faces)
        t, c = time.perf_counter(), time.process_time()
        segs = segment_cloud(cloud.points, normals, seed=0)
        seconds, cpu = time.perf_counter() - t, time.process_time() - c
        best[path.stem.lower()] = (cloud, segs[0].labels)
        rows.append({"tool": path.stem.lower(), "n_points": len(cloud), "parts": segs[0].n_segments,
                     "n_segmentations": len(segs), "error_m": float(segs[0].error),
                     "seconds": round(seconds, 3), "cpu_seconds": round(cpu, 3)})
    secs = np.array([r["seconds"] for r in rows])
    return ({"n_scans": len(rows), "mean_seconds": float(secs.mean()),
             "mean_cpu_seconds": float(np.mean([r["cpu_seconds"] for r in rows])),
             "median_seconds": float(np.median(secs)), "max_seconds": float(secs.max()),
             "per_scan": rows}, best)


def _ptools_per_cloud(raw: Path, artec_best: dict, n_kinect: int | None) -> dict | None:
    try:
        from ptool.geometry.extraction import extract_ptools
    except ImportError:
        return None
    from ptool.io import Cloud, load_cloud
    from ptool.data.kinect import simulate_kinect_scan
    from ptool.geometry.segmentation import segment_cloud
    from ptool.data.testsets import SMALLARTEC_TOOLS, artec_masses

    masses = artec_masses(raw)

    def count(cloud, labels, tool):
        mass = float(np.clip(masses.get(tool, 0.1), 0.001, 1.0))
        ext = extract_ptools(Cloud(cloud.points, None, None, labels), mass_kg=mass, seed=0, name=tool)
        return len(ext.table)

    artec = {tool: count(c, l, tool) for tool, (c, l) in artec_best.items()}
    kinect = {}
    for tool in list(SMALLARTEC_TOOLS)[:n_kinect]:
        scan = simulate_kinect_scan(load_cloud(raw / "toolartec" / f"{tool}.ply"), seed=0)
        labels = segment_cloud(scan.points, scan.normals, seed=0)[0].labels
        kinect[tool] = count(scan, labels, tool)
    return {"toolartec": {"mean": float(np.mean(list(artec.values()))), "per_cloud": artec},
            "toolkinect": {"mean": float(np.mean(list(kinect.values()))), "per_cloud": kinect}}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m bench.bench_segmentation")
    parser.add_argument("--quick", action="store_true", help="subsample the clouds")
    args = parser.parse_args(sys.argv[1:] if argv is None and __name__ == "__main__" else argv or [])
    os.environ.setdefault("PTOOL_PROGRESS", "0")
    raw = ROOT / "data" / "raw"
    if not (raw / "toolweb").is_dir():
        sys.exit("bench_segmentation: data/raw is missing; run the datasets stage first")
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    report = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                          "loadavg_before": [round(x, 2) for x in load_before]},
              "quick": bool(args.quick)}
    print("ToolWeb agreement ...", file=sys.stderr)
    report["toolweb_agreement"] = _toolweb_agreement(raw, 4 if args.quick else 1)
    print("ingest ...", file=sys.stderr)
    report["ingest"] = _ingest_times(raw)
    print("ToolArtec segmentation ...", file=sys.stderr)
    report["toolartec_segmentation"], best = _artec_segmentation(raw, 5 if args.quick else None)
    print("p-tools per cloud ...", file=sys.stderr)
    report["ptools_per_cloud"] = _ptools_per_cloud(raw, best, 3 if args.quick else None)
    report["machine"]["loadavg_after"] = [round(x, 2) for x in os.getloadavg()]
    report["total_seconds"] = round(time.perf_counter() - t0, 1)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(report, indent=2) + "\n")
    summary = {k: report["toolweb_agreement"][k] for k in ("mean_ari", "mean_oracle_ari", "part_count_agreement")}
    print(f"wrote {OUT.relative_to(ROOT)}: {summary}", file=sys.stderr)


if __name__ == "__main__":
    main()
