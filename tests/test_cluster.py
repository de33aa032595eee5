"""simulate_many on a real Dask cluster: a ``dask scheduler`` and two ``dask worker`` processes
on localhost, one worker killed mid-batch; the batch completes with the local run's results. A
worker whose CPU kernels differ from the driver's is refused."""
import os
import signal
import socket
import subprocess
import threading
import time

import pandas as pd
import pytest

from ptool.cpu import has_avx2
from ptool.errors import PtoolError
from ptool.sim.batch import simulate_many
from test_batch import CHUNK, N_PTOOLS, TRIALS, ptools

TASK = "rolling_dough"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(venv_bin, repo_root, *args, env: dict | None = None) -> subprocess.Popen:
    """``dask *args`` in this process's environment, with ``env`` over it."""
    return subprocess.Popen([str(venv_bin / "dask"), *args], cwd=repo_root,
                            env=os.environ | {"PYTHONPATH": str(repo_root)} | (env or {}),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def run_cluster(venv_bin, repo_root, n_workers: int, worker_env: dict | None = None):
    """(scheduler address, [worker processes]): the README's cluster section, on localhost;
    the workers inherit this process's pinned environment, with ``worker_env`` over it."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{free_port()}"
    procs = [start(venv_bin, repo_root, "scheduler", "--host", "127.0.0.1", "--port",
                   address.rsplit(":", 1)[1], "--dashboard-address", ":0")]
    procs += [start(venv_bin, repo_root, "worker", address, "--nworkers", "1", "--nthreads", "1",
                    "--dashboard-address", ":0", env=worker_env) for _ in range(n_workers)]
    try:
        with Client(address, timeout=60) as client:
            client.wait_for_workers(n_workers, timeout=90)
        yield address, procs[1:]
    finally:
        for proc in procs:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.fixture
def cluster(venv_bin, repo_root):
    """A scheduler and two workers, as the README starts them."""
    yield from run_cluster(venv_bin, repo_root, 2)


@pytest.fixture
def other_kernels_cluster(venv_bin, repo_root):
    """One worker whose OpenBLAS uses other kernels than the driver's (as a worker started
    without ``ptool pinned`` may)."""
    yield from run_cluster(venv_bin, repo_root, 1, {"OPENBLAS_CORETYPE": "Sandybridge"})


def test_batch_survives_a_killed_worker(cluster, tmp_path):
    address, workers = cluster
    out = tmp_path / "sim"
    n_chunks = N_PTOOLS // CHUNK
    killed = {}

    def kill_after_first_chunk():
        deadline = time.time() + 120
        while time.time() < deadline and not list(out.glob("chunk_*.parquet")):
            time.sleep(0.02)
        killed["chunks_done"] = len(list(out.glob("chunk_*.parquet")))
        os.killpg(workers[0].pid, signal.SIGKILL)  # the worker and its nanny: a lost machine
        workers[0].wait()

    killer = threading.Thread(target=kill_after_first_chunk)
    killer.start()
    on_cluster = simulate_many(ptools(), TASK, trials=TRIALS, out_dir=out, chunk_size=CHUNK,
                               scheduler=address, progress=False)
    killer.join()
    assert 1 <= killed["chunks_done"] < n_chunks, "the worker should be killed mid-batch"
    assert workers[0].poll() is not None and workers[1].poll() is None
    assert len(list(out.glob("chunk_*.parquet"))) == n_chunks
    local = simulate_many(ptools(), TASK, trials=TRIALS, out_dir=tmp_path / "local",
                          chunk_size=CHUNK, scheduler="sync", progress=False)
    on_cluster.attrs, local.attrs = {}, {}
    pd.testing.assert_frame_equal(on_cluster, local)


@pytest.mark.skipif(not has_avx2(), reason="the pin applies to x86-64 CPUs with AVX2")
def test_a_worker_with_other_kernels_is_refused(other_kernels_cluster, tmp_path):
    address, _ = other_kernels_cluster
    with pytest.raises(PtoolError, match="Dask worker tcp:.*ptool pinned dask worker"):
        simulate_many(ptools(), TASK, trials=TRIALS, out_dir=tmp_path / "sim", chunk_size=CHUNK,
                      scheduler=address, progress=False)
    assert not list((tmp_path / "sim").glob("chunk_*.parquet")), "no chunk of other kernels kept"
