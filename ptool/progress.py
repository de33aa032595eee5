"""Progress bars on the terminal's stderr, never in a notebook's cell outputs."""
import io
import os
import sys

from tqdm import tqdm


def _terminal_stderr():
    """A text stream on the process's original stderr file descriptor, or None.

    Inside a Jupyter kernel ``sys.stderr`` is captured into the notebook, but its
    ``fileno()`` is a copy of the kernel's original stderr (the terminal running
    ``dvc repro``), so writing there keeps bars out of the executed notebook.
    """
    try:
        return open(sys.stderr.fileno(), "w", closefd=False)
    except (io.UnsupportedOperation, AttributeError, OSError):
        return None


def progress(iterable=None, total: int | None = None, desc: str = ""):
    """Wrap ``iterable`` in a tqdm bar on the terminal's stderr (``PTOOL_PROGRESS=0`` hides it)."""
    stream = _terminal_stderr()
    disable = stream is None or os.environ.get("PTOOL_PROGRESS", "1") == "0"
    return tqdm(iterable, total=total, desc=desc, file=stream, disable=disable,
                dynamic_ncols=True, leave=False, mininterval=1.0)
