"""Run one pipeline notebook through papermill and export it, reproducibly.

``run_notebook("01_datasets", {"params_file": "params.yaml"})`` executes
``notebooks/01_datasets.ipynb`` with kernel ``python3`` in the repository root, writes the
executed copy to ``reports/notebooks/`` and an HTML export to ``reports/html/``, and strips
everything volatile (papermill timestamps and durations, cell ids, execution metadata) so
two runs with the same inputs give byte-identical files.
"""
import json
import os
import tempfile
import time
from pathlib import Path

import nbformat

from ptool.errors import PtoolError
from ptool.io import atomic_write
from ptool.paths import repo_root

KERNEL = "python3"
TIMES_ENV = "PTOOL_STAGE_TIMES"   # a folder: each run's wall time is written there as JSON
VOLATILE_CELL_KEYS = ("papermill", "execution", "ExecuteTime", "collapsed", "scrolled")


def run_notebook(name: str, parameters: dict | None = None, root: Path | None = None,
                 report_name: str | None = None) -> Path:
    """Execute ``notebooks/<name>.ipynb``; return the path of the HTML report.

    ``report_name`` (default ``name``) names the executed copy and the HTML, so one notebook
    run once per task (``03_simulate_hammering_nail``) keeps one report per run.

    Raises `PtoolError` when the notebook does not exist or a cell fails (the executed copy,
    with the failing cell's traceback, is still written for inspection).
    """
    import papermill as pm

    root = root or repo_root()
    source = root / "notebooks" / f"{name}.ipynb"
    if not source.is_file():
        known = ", ".join(sorted(p.stem for p in (root / "notebooks").glob("*.ipynb")))
        raise PtoolError(f"{source}: no such notebook (known: {known or 'none'})")
    report_name = report_name or name
    executed = root / "reports" / "notebooks" / f"{report_name}.ipynb"
    html = root / "reports" / "html" / f"{report_name}.html"
    executed.parent.mkdir(parents=True, exist_ok=True)
    html.parent.mkdir(parents=True, exist_ok=True)
    # Open3D would announce its WebVisualizer in the first output that imports it.
    env = {"PYTHONHASHSEED": "0", "OPEN3D_DISABLE_WEB_VISUALIZER": "true"}
    old = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    failure = None
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / f"{name}.ipynb"
        try:
            pm.execute_notebook(str(source), str(raw), parameters=parameters or {},
                                kernel_name=KERNEL, cwd=str(root), progress_bar=False,
                                log_output=False)
        except pm.PapermillExecutionError as exc:
            failure = exc
        except Exception as exc:  # the kernel died or could not start: no notebook to keep
            _record_time(report_name, time.perf_counter() - start, False)
            raise PtoolError(f"notebook {name} could not run: {type(exc).__name__}: {exc}") from exc
        finally:
            _restore_env(old)
        nb = strip_volatile(nbformat.read(raw, as_version=4))
    _write_atomic(executed, nbformat.writes(nb) + "\n")
    _write_atomic(html, export_html(nb))
    _record_time(report_name, time.perf_counter() - start, failure is None)
    if failure is not None:
        raise PtoolError(f"notebook {name} failed in cell {failure.exec_count}: "
                         f"{failure.ename}: {failure.evalue} (see {executed})")
    return html


def strip_volatile(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Drop run-dependent metadata; give cells stable ids (``cell-<index>``); merge each cell's
    consecutive outputs to one stream (where the kernel cuts a print into messages depends on
    timing)."""
    nb.metadata.pop("papermill", None)
    nb.metadata.pop("widgets", None)
    for index, cell in enumerate(nb.cells):
        cell["id"] = f"cell-{index}"
        for key in VOLATILE_CELL_KEYS:
            cell.metadata.pop(key, None)
        if "outputs" in cell:
            cell["outputs"] = merged_streams(cell["outputs"])
    return nb


def merged_streams(outputs: list) -> list:
    """``outputs`` with each run of consecutive outputs to the same stream joined into one."""
    merged = []
    for out in outputs:
        last = merged[-1] if merged else None
        if (out.get("output_type") == "stream" and last is not None
                and last.get("output_type") == "stream" and last.get("name") == out.get("name")):
            last["text"] += out["text"]
        else:
            merged.append(out)
    return merged


def export_html(nb: nbformat.NotebookNode) -> str:
    """The notebook as a standalone HTML page (nbconvert's lab template)."""
    from nbconvert import HTMLExporter

    body, _ = HTMLExporter(template_name="lab").from_notebook_node(nb)
    return body


def _record_time(report_name: str, seconds: float, ok: bool) -> None:
    """Write ``{"stage", "wall_s", "ok"}`` to $PTOOL_STAGE_TIMES/<report_name>.json if set.

    Wall times never enter the reports (they would break byte-identical reruns); the
    pipeline benchmark collects them from here.
    """
    folder = os.environ.get(TIMES_ENV)
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        record = {"stage": report_name, "wall_s": round(seconds, 2), "ok": ok}
        _write_atomic(Path(folder) / f"{report_name}.json", json.dumps(record) + "\n")


def _write_atomic(path: Path, text: str) -> None:
    with atomic_write(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def _restore_env(old: dict) -> None:
    for key, value in old.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
