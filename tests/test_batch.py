"""simulate_many on a local Dask cluster of 2 workers: interrupted, then resumed."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ptool.sim.batch import simulate_many
from sim_tools import FORK, PIN

TESTS = Path(__file__).resolve().parent
N_PTOOLS, CHUNK, TRIALS = 12, 2, 2


def ptools() -> np.ndarray:
    rows = []
    for i in range(N_PTOOLS):
        v = (PIN if i % 2 == 0 else FORK).copy()
        v[20] = 0.1 + 0.05 * i  # every p-tool its own mass
        rows.append(v)
    return np.array(rows)


JOB = textwrap.dedent(f"""
    import sys
    sys.path.insert(0, {str(TESTS)!r})
    import numpy as np
    from ptool.sim.batch import simulate_many
    from test_batch import ptools

    if __name__ == "__main__":
        df = simulate_many(ptools(), "rolling_dough", trials={TRIALS}, out_dir=sys.argv[1],
                           chunk_size={CHUNK}, workers=2, progress=True)
        print("DONE", len(df))
""")


def _start(script: Path, out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(script), str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def vouched(out: Path) -> list[str]:
    """The chunks the manifest in ``out`` vouches for (none before it exists)."""
    path = out / "manifest.json"
    return sorted(json.loads(path.read_text())["chunks"]) if path.exists() else []


def test_interrupted_batch_resumes_without_redoing_chunks(tmp_path):
    script = tmp_path / "job.py"
    script.write_text(JOB)
    out = tmp_path / "sim"
    n_chunks = N_PTOOLS // CHUNK
    proc = _start(script, out)
    deadline = time.time() + 120
    while time.time() < deadline and not vouched(out):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the job and its Dask workers, all at once
    proc.wait()
    done = [out / name for name in vouched(out)]  # a chunk written but not vouched for reruns
    assert 1 <= len(done) < n_chunks, "the job should have been killed halfway"
    before = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in done}

    proc = _start(script, out)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr[-2000:]
    assert "DONE" in stdout and "simulate rolling_dough" not in stdout  # bar on stderr only
    after = sorted(out.glob("chunk_*.parquet"))
    assert len(after) == n_chunks
    for p in after:
        if p.name in before:  # finished chunks were not redone
            assert (p.stat().st_ino, p.stat().st_mtime_ns) == before[p.name]

    resumed = pd.concat([pd.read_parquet(p) for p in after], ignore_index=True).set_index("ptool")
    straight = simulate_many(ptools(), "rolling_dough", trials=TRIALS, out_dir=tmp_path / "ref",
                             chunk_size=CHUNK, scheduler="sync", progress=False)
    pd.testing.assert_frame_equal(resumed, straight, check_like=False)
    assert resumed["value"].notna().sum() >= N_PTOOLS // 2
