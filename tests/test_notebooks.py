"""Committed notebooks are clean; the runner is reproducible byte for byte."""
import ast
from pathlib import Path

import nbformat
import pytest

from ptool import PtoolError
from ptool.pipeline.runner import run_notebook

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_notebook_is_clean(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(not c.outputs and c.execution_count is None for c in code), "strip outputs"
    tagged = [c for c in code if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, "exactly one cell tagged 'parameters'"
    assert tagged[0] is code[0], "the parameters cell is the first code cell"
    for node in ast.parse(tagged[0].source).body:
        assert isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant), \
            "the parameters cell holds only literal assignments"
    assert "params_file" in tagged[0].source


def make_root(tmp_path: Path) -> Path:
    """A minimal project: dvc.yaml marker and one notebook using a parameter, a figure and Open3D."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    (tmp_path / "dvc.yaml").write_text("stages: {}\n")
    (tmp_path / "notebooks").mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("n = 3"),
                nbformat.v4.new_code_cell(
                    "import numpy as np, matplotlib.pyplot as plt\n"
                    "rng = np.random.default_rng(n)\nplt.plot(rng.random(n))\nprint({'a', 'b', 'c'})"),
                nbformat.v4.new_code_cell(  # Open3D must not announce itself in the output
                    "import pathlib, open3d; print(pathlib.Path.cwd().name)")]
    nb.cells[0].metadata["tags"] = ["parameters"]
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, tmp_path / "notebooks" / "tiny.ipynb")
    return tmp_path


def test_runner_is_byte_identical_and_runs_in_repo_root(tmp_path):
    root = make_root(tmp_path / "proj")
    html = run_notebook("tiny", {"n": 5}, root=root)
    first = (root / "reports/notebooks/tiny.ipynb").read_bytes(), html.read_bytes()
    run_notebook("tiny", {"n": 5}, root=root)
    second = (root / "reports/notebooks/tiny.ipynb").read_bytes(), html.read_bytes()
    assert first == second
    executed = nbformat.reads(first[0].decode(), as_version=4)
    assert executed.cells[-1].outputs[0]["text"].strip() == "proj"
    assert "papermill" not in executed.metadata
    assert b'"image/png"' in first[0]


def test_failing_notebook_raises_and_keeps_the_executed_copy(tmp_path):
    root = make_root(tmp_path)
    with pytest.raises(PtoolError, match="notebook tiny failed"):
        run_notebook("tiny", {"n": "'three'"}, root=root)
    assert (root / "reports/notebooks/tiny.ipynb").is_file()


def test_a_print_cut_into_several_stream_messages_is_one_output():
    from nbformat.v4 import new_code_cell, new_notebook, new_output

    from ptool.pipeline.runner import strip_volatile

    cell = new_code_cell("print(x)", outputs=[new_output("stream", name="stdout", text="a long line"),
                                              new_output("stream", name="stdout", text="\n"),
                                              new_output("stream", name="stderr", text="warn\n"),
                                              new_output("stream", name="stdout", text="next\n")])
    outputs = strip_volatile(new_notebook(cells=[cell])).cells[0].outputs
    assert [(o.name, o.text) for o in outputs] == [("stdout", "a long line\n"), ("stderr", "warn\n"),
                                                   ("stdout", "next\n")]
