"""Simulate many p-tools on Dask, in resumable chunks.

``simulate_many`` splits the p-tools into chunks of ``chunk_size``; each chunk is simulated on
a Dask worker (one fresh PyBullet client per run) and written by the driver to
``out_dir/chunk_NNNNN.parquet`` atomically (temporary file, then ``os.replace``) as soon as it
finishes.  Rerunning with the same inputs skips every chunk already done, so a run killed
halfway resumes without redoing or losing finished work.  ``out_dir/manifest.json`` records what
the chunks belong to (task, trials, seed, chunk size, a digest of the p-tools and of the
simulation code) and the sha256 of each chunk once written; a different run pointed at the same
folder is refused, or restarted, and so are chunks with no manifest; a chunk the manifest does
not vouch for is run again. DVC does not hash the manifest (`.dvcignore`).

Every p-tool of a batch uses the same ``seed`` (trial t seeded from (seed, t)), exactly as
``simulate(p, task, seed)``: the result of a p-tool never depends on its neighbours, its chunk or
its worker, and p-tools are compared under common random numbers.

A failed or crashing run (exception, NaN, explosion, even a worker process dying) is recorded as
failed with its reason; it never stops the batch. What stops it is a worker of an existing
cluster whose CPU kernels are not the driver's (`ptool.cpu`): its runs could differ.
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
import resource
import sys
import warnings
from functools import partial
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.cpu import active_kernels
from ptool.errors import PtoolError
from ptool.geometry.ptool import VECTOR_NAMES, PTool, validate_vector
from ptool.geometry.superquadric import KINDS
from ptool.io import atomic_write, write_text
from ptool.sim.run import DEFAULT_TRIALS, simulate_run
from ptool.sources import module_sources
from ptool.tasks import REGISTRY, check_task, get_task

KIND_COLUMNS = ("grasp_kind", "action_kind")


# --------------------------------------------------------------------------- inputs
def as_table(ptools) -> pd.DataFrame:
    """p-tools (DataFrame with the `VECTOR_NAMES` columns and the part kinds, (n, 21) array, or
    list of vectors / PTool objects) -> a DataFrame of `VECTOR_NAMES`, grasp_kind, action_kind
    with the caller's index (superquadric parts where no kind is given)."""
    if isinstance(ptools, pd.DataFrame):
        missing = [c for c in VECTOR_NAMES if c not in ptools.columns]
        if missing:
            raise PtoolError(f"a p-tool table needs the 21 columns of "
                             f"ptool.geometry.ptool.VECTOR_NAMES; missing {missing}")
        X = ptools[list(VECTOR_NAMES)].to_numpy(dtype=np.float64)
        kinds = {k: (ptools[k].astype(str).to_numpy() if k in ptools.columns
                     else np.full(len(ptools), "superquadric")) for k in KIND_COLUMNS}
        index = ptools.index
    else:
        rows, gk, ak = [], [], []
        for p in ptools:
            if isinstance(p, PTool):
                rows.append(p.to_vector())
                gk.append(p.grasp.kind)
                ak.append(p.action.kind)
            else:
                rows.append(np.asarray(p, float).reshape(-1))
                gk.append("superquadric")
                ak.append("superquadric")
        if any(r.size != 21 for r in rows):
            raise PtoolError("every p-tool vector must have 21 numbers")
        X = np.array(rows, float).reshape(-1, 21)
        kinds = {"grasp_kind": np.array(gk), "action_kind": np.array(ak)}
        index = pd.RangeIndex(len(X), name="ptool")
    out = pd.DataFrame(X, columns=list(VECTOR_NAMES), index=index)
    for k, v in kinds.items():
        bad = sorted(set(v) - set(KINDS))
        if bad:
            raise PtoolError(f"unknown part kind(s) {bad} in column {k}; use {KINDS}")
        out[k] = v
    if out.index.name is None:
        out.index.name = "ptool"
    return out


# --------------------------------------------------------------------------- one chunk
def _run_rows(rows: list, task: str, trials: int, seed: int, on_invalid: str):
    """Simulate rows [(label, vector, grasp_kind, action_kind)].

    Returns (records, peak RSS of this process in MB, CPU seconds spent)."""
    import time

    cpu0 = time.process_time()
    recs = []
    for label, vec, gk, ak in rows:
        values, reasons = [], []
        try:
            validate_vector(vec)
            for t in range(trials):
                r = simulate_run(vec, task, seed, t, grasp_kind=gk, action_kind=ak)
                values.append(r.value)
                reasons.append(r.reason)
        except PtoolError as exc:
            if on_invalid == "raise":
                raise
            values = [float("nan")] * trials
            reasons = [f"invalid p-tool: {exc}"] * trials
        recs.append(_record(label, task, values, reasons))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return recs, peak, time.process_time() - cpu0


def _run_rows_checked(kernels: dict, rows: list, task: str, trials: int, seed: int,
                      on_invalid: str):
    """`_run_rows` on a Dask worker, refused (`PtoolError`) where the worker's CPU kernels
    (`ptool.cpu.active_kernels`) are not ``kernels``, the driver's, or cannot be read: its runs
    could differ from the driver's."""
    from distributed import get_worker

    try:
        mine = active_kernels()
    except Exception as exc:  # noqa: BLE001 - a worker that cannot say is not trusted
        raise PtoolError(f"Dask worker {get_worker().address}: cannot read its CPU kernels "
                         f"({type(exc).__name__}: {exc})") from None
    if mine != kernels:
        raise PtoolError(f"Dask worker {get_worker().address}: its CPU kernels {mine} are not "
                         f"the driver's {kernels}, so its runs could differ from the driver's. "
                         "Start each worker with `ptool pinned dask worker ...` on an x86-64 CPU "
                         "with AVX2 and the same environment.lock, and import ptool before numpy "
                         "in the driver (README, 'Running the simulations on a Dask cluster')")
    return _run_rows(rows, task, trials, seed, on_invalid)


def _record(label, task, values, reasons) -> dict:
    v = np.asarray(values, float)
    good = np.isfinite(v)
    rec = {"ptool": label, "task": task}
    for t, (x, why) in enumerate(zip(values, reasons)):
        rec[f"value_{t}"] = float(x)
        rec[f"reason_{t}"] = why
    rec["value"] = float(v[good].mean()) if good.any() else float("nan")
    rec["median"] = float(np.median(v[good])) if good.any() else float("nan")
    rec["n_failed"] = int((~good).sum())
    rec["reasons"] = "; ".join(sorted({r for r in reasons if r}))
    return rec


def _write_atomic(df: pd.DataFrame, path: Path) -> None:
    with atomic_write(path) as tmp:
        df.to_parquet(tmp, index=False)


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _write_manifest(path: Path, manifest: dict, chunks: dict) -> None:
    """``manifest`` with the ``chunks`` it vouches for (file name -> sha256), written atomically."""
    write_text(path, json.dumps({**manifest, "chunks": chunks}, indent=1, sort_keys=True) + "\n")


def _vouched_chunks(path: Path, manifest: dict, on_mismatch: str) -> dict:
    """The chunks the manifest at ``path`` vouches for (file name -> sha256) when it is this
    run's (``manifest["digest"]``); otherwise a fresh manifest is written and {} returned, the
    chunks beside it (another run's, or with no manifest) first refused (``on_mismatch="raise"``,
    PtoolError) or deleted (``"restart"``)."""
    chunks = sorted(path.parent.glob("chunk_*.parquet"))
    old = json.loads(path.read_text()) if path.exists() else None
    if old is not None and old.get("digest") == manifest["digest"]:
        return dict(old.get("chunks", {}))
    if chunks:
        why = ("chunk files but no manifest.json (a folder DVC restored has none)" if old is None
               else "chunks of a different run (other p-tools, task, trials, seed, chunk size "
                    "or simulation code)")
        if on_mismatch == "raise":
            raise PtoolError(f"{path.parent} holds {why}; use another out_dir or delete that "
                             "folder")
        print(f"{path.parent}: deleting {len(chunks)} chunk(s), {why}", file=sys.stderr)
        for chunk in chunks:
            chunk.unlink()
    _write_manifest(path, manifest, {})
    return {}


def simulation_sources(task: str) -> list[Path]:
    """The source files a run of ``task`` depends on: this module, the task's world and every
    ptool module they import, directly or not (the physics, the p-tool geometry, the task
    registry, and the aggregation here). The other tasks' world modules are left out, so that
    changing one world leaves the other tasks' runs valid."""
    others = {t.world for t in REGISTRY.values()} - {get_task(task).world}
    return sorted(path for name, path in module_sources({__name__}).items() if name not in others)


def code_fingerprint(task: str) -> str:
    """sha256 of every source file a run of ``task`` depends on (`simulation_sources`) and of
    the pybullet version: changed physics, aggregation or engine, stale chunks."""
    from importlib.metadata import version

    h = hashlib.sha256(f"pybullet {version('pybullet')}".encode())
    for path in simulation_sources(task):
        h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def _digest(table: pd.DataFrame, task, trials, seed, chunk_size) -> str:
    h = hashlib.sha256(code_fingerprint(task).encode())
    h.update(np.ascontiguousarray(table[list(VECTOR_NAMES)].to_numpy()).tobytes())
    h.update("|".join(table["grasp_kind"]).encode())
    h.update("|".join(table["action_kind"]).encode())
    h.update("|".join(map(str, table.index)).encode())
    h.update(f"{task}|{trials}|{seed}|{chunk_size}".encode())
    return h.hexdigest()


# --------------------------------------------------------------------------- driver
def simulate_many(ptools, task: str, trials: int = DEFAULT_TRIALS, out_dir=None,
                  chunk_size: int = 50, scheduler=None, workers: int = 2, progress: bool = True,
                  seed: int = 0, on_invalid: str = "raise",
                  on_mismatch: str = "raise") -> pd.DataFrame:
    """Simulate every p-tool ``trials`` times in ``task`` on Dask; resumable.

    Parameters
    ----------
    ptools : DataFrame (the 21 vector columns named ``ptool.geometry.ptool.VECTOR_NAMES``
        plus grasp_kind and action_kind), (n, 21) array, or a list of vectors / PTool objects.
    task : one of `ptool.tasks.TASKS`.
    trials : runs per p-tool (trial t seeded from (seed, t)).
    out_dir : folder for the chunk files and manifest (required).
    chunk_size : p-tools per chunk (the unit of work, writing and resuming).
    scheduler : None -> a local cluster of ``workers`` single-threaded processes;
        "tcp://host:port" -> that existing cluster (results are written by this process, so
        workers need no shared disk; a worker whose CPU kernels are not this process's is
        refused, PtoolError); "sync" -> in this process, without Dask (debugging).
    workers : processes of the local cluster.
    progress : tqdm bar on the terminal's stderr.
    seed : base seed.
    on_invalid : "raise" refuses a batch holding a malformed or out-of-range p-tool
        (PtoolError, before anything runs); "fail" records such p-tools as failed.
    on_mismatch : what to do when ``out_dir`` holds chunks of a different run (other p-tools,
        task, trials, seed, chunk size or simulation code) or chunks with no manifest (a folder
        DVC restored): "raise" (PtoolError) or "restart" (delete those chunks and start afresh;
        for pipeline stages whose inputs changed).

    Returns
    -------
    DataFrame indexed by p-tool with task, value_t and reason_t per trial, value (mean of valid
    runs), median, n_failed and reasons; ``df.attrs["worker_peak_rss_mb"]`` holds the largest
    worker peak RSS seen in this call (NaN when every chunk was already on disk) and
    ``df.attrs["cpu_s"]`` the CPU seconds the workers spent.
    """
    check_task(task)
    if out_dir is None:
        raise PtoolError("simulate_many needs out_dir (the folder that holds its chunks)")
    if not isinstance(trials, (int, np.integer)) or trials < 1:
        raise PtoolError(f"trials must be a positive integer, got {trials!r}")
    if on_invalid not in ("raise", "fail"):
        raise PtoolError("on_invalid must be 'raise' or 'fail'")
    chunk_size = int(chunk_size)
    if chunk_size < 1:
        raise PtoolError("chunk_size must be >= 1")
    table = as_table(ptools)
    if on_invalid == "raise":
        for label, row in zip(table.index, table[list(VECTOR_NAMES)].to_numpy()):
            try:
                validate_vector(row)
            except PtoolError as exc:
                raise PtoolError(f"p-tool {label!r}: {exc}") from None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    digest = _digest(table, task, trials, seed, chunk_size)
    manifest = {"task": task, "trials": int(trials), "seed": int(seed),
                "chunk_size": chunk_size, "n_ptools": len(table), "digest": digest}
    if on_mismatch not in ("raise", "restart"):
        raise PtoolError("on_mismatch must be 'raise' or 'restart'")
    mpath = out / "manifest.json"
    vouched = _vouched_chunks(mpath, manifest, on_mismatch)

    n_chunks = (len(table) + chunk_size - 1) // chunk_size
    paths = [out / f"chunk_{k:05d}.parquet" for k in range(n_chunks)]
    vec = table[list(VECTOR_NAMES)].to_numpy()
    labels = list(table.index)
    gk, ak = table["grasp_kind"].tolist(), table["action_kind"].tolist()

    def rows_of(k):
        s = slice(k * chunk_size, min((k + 1) * chunk_size, len(table)))
        return [(labels[i], vec[i], gk[i], ak[i]) for i in range(len(table))[s]]

    todo = [k for k in range(n_chunks)
            if not paths[k].exists() or vouched.get(paths[k].name) != _sha256(paths[k])]
    if progress:
        from ptool.progress import progress as _bar

        bar = _bar(total=len(table), desc=f"simulate {task}")
    else:
        from tqdm import tqdm

        bar = tqdm(total=len(table), disable=True)
    bar.update(len(table) - sum(len(rows_of(k)) for k in todo))
    peak = float("nan")
    cpu = 0.0

    def finish(k, recs, pk, cpu_s):
        nonlocal peak, cpu
        _write_atomic(pd.DataFrame(recs), paths[k])
        vouched[paths[k].name] = _sha256(paths[k])
        _write_manifest(mpath, manifest, vouched)
        peak = pk if not np.isfinite(peak) else max(peak, pk)
        cpu += cpu_s
        bar.update(len(recs))

    if todo:
        if scheduler == "sync":
            for k in todo:
                finish(k, *_run_rows(rows_of(k), task, trials, seed, on_invalid))
        else:
            _run_on_dask(todo, rows_of, task, trials, seed, on_invalid, scheduler, workers, finish)
    bar.close()
    df = pd.concat([pd.read_parquet(pth) for pth in paths], ignore_index=True)
    df = df.set_index("ptool")
    df.index.name = table.index.name
    df.attrs["worker_peak_rss_mb"] = peak
    df.attrs["cpu_s"] = cpu  # CPU seconds the workers spent on the chunks run in this call
    return df


def _run_on_dask(todo, rows_of, task, trials, seed, on_invalid, scheduler, workers, finish):
    from distributed import Client, LocalCluster, as_completed

    cluster, job = None, _run_rows
    if scheduler is None:
        with warnings.catch_warnings():  # e.g. "port in use": nothing for a report to show
            warnings.simplefilter("ignore")
            cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                                   dashboard_address=":0", silence_logs=logging.ERROR)
            client = Client(cluster)
    else:  # workers started elsewhere: each chunk checks its worker's kernels first
        client = Client(scheduler)
        job = partial(_run_rows_checked, active_kernels())
    try:
        futs = {}
        for k in todo:
            f = client.submit(job, rows_of(k), task, trials, seed, on_invalid,
                              key=f"sim-{task}-{k}-{os.getpid()}", pure=False, retries=0)
            futs[f] = k
        for f in as_completed(list(futs)):
            k = futs[f]
            try:
                recs, pk, cpu_s = f.result()
            except PtoolError:
                raise
            except Exception as exc:  # noqa: BLE001 - a worker died: run the rows one by one
                print(f"chunk {k}: {type(exc).__name__}; retrying its p-tools one by one",
                      file=sys.stderr)
                recs, pk, cpu_s = _rows_one_by_one(client, job, rows_of(k), task, trials, seed,
                                                   on_invalid)
            finish(k, recs, pk, cpu_s)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _rows_one_by_one(client, job, rows, task, trials, seed, on_invalid):
    recs, peak, cpu = [], 0.0, 0.0
    for row in rows:
        try:
            r, pk, cpu_s = client.submit(job, [row], task, trials, seed, on_invalid,
                                         pure=False, retries=0).result()
            recs += r
            peak, cpu = max(peak, pk), cpu + cpu_s
        except PtoolError:
            raise
        except Exception as exc:  # noqa: BLE001
            why = f"error: worker crashed ({type(exc).__name__})"
            recs.append(_record(row[0], task, [float("nan")] * trials, [why] * trials))
    return recs, peak, cpu
