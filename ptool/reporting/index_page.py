"""The page a reader opens first: ``reports/html/index.html``.

Tables beside the paper's numbers, figures (PNG, embedded), a few interactive 3D views
(plotly, its script written once beside the page so it works offline) and links to every
stage's report.
"""
import base64
import html
import io
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ptool.io import atomic_write
from ptool.reporting.style import PART_HEX

STYLE = """body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:0.9em;margin:0.5em 0 1.5em}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f3f3f3}
img{max-width:100%}h2{border-bottom:1px solid #ddd;padding-bottom:0.2em}"""


def png_tag(fig: plt.Figure, dpi: int = 90) -> str:
    """An <img> with the figure embedded as PNG (no timestamps: deterministic bytes)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return f'<img src="data:image/png;base64,{base64.b64encode(buffer.getvalue()).decode()}">'


def points_3d(points: np.ndarray, labels: np.ndarray, title: str, index: int) -> str:
    """A plotly 3D scatter of a tool coloured grasp (red) / action (green) / unused (grey),
    as an HTML fragment; ``index`` 0 loads plotly's script (see `write_plotly_js`)."""
    import plotly.graph_objects as go

    colours = PART_HEX[labels]
    fig = go.Figure(go.Scatter3d(x=points[:, 0], y=points[:, 1], z=points[:, 2], mode="markers",
                                 marker={"size": 2, "color": colours}))
    fig.update_layout(title=title, height=420, margin={"l": 0, "r": 0, "t": 40, "b": 0},
                      scene={"aspectmode": "data"})
    return fig.to_html(full_html=False, include_plotlyjs="plotly.min.js" if index == 0 else False,
                       div_id=f"view-{index}")


def write_plotly_js(folder: Path) -> None:
    """Write plotly's script beside the page, so the 3D views work without a network."""
    from plotly.offline import get_plotlyjs

    with atomic_write(folder / "plotly.min.js") as tmp:
        tmp.write_text(get_plotlyjs(), encoding="utf-8")


def build_index(path: Path, sections: list[tuple[str, str]], stage_reports: list[str]) -> None:
    """Write the page: ``sections`` are (heading, HTML body) in order."""
    links = "".join(f'<li><a href="{name}">{Path(name).stem}</a></li>' for name in stage_reports)
    body = "".join(f"<h2>{html.escape(h)}</h2>\n{content}\n" for h, content in sections)
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>ptool: reproduced results"
            f"</title><style>{STYLE}</style></head><body><h1>ptool: reproduced results</h1>"
            f"{body}<h2>Stage reports</h2><ul>{links}</ul></body></html>\n")
    with atomic_write(path) as tmp:
        tmp.write_text(page, encoding="utf-8")


def table_html(table: pd.DataFrame) -> str:
    """A table with numbers to 3 decimals."""
    return table.to_html(float_format=lambda x: f"{x:.3f}", na_rep="")
