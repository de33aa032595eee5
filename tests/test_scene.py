"""Rendered scenes of a placed p-tool."""
import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest

from ptool.tasks import TASKS
from ptool.reporting.scenes import render_scene, render_scene_image
from sim_tools import HAMMER


@pytest.mark.parametrize("task", TASKS)
def test_scene_shows_the_tool(task):
    img = render_scene(HAMMER, task, width=96, height=72)
    assert img.shape == (72, 96, 3) and img.dtype == np.uint8
    blue = (img[..., 2] > 150) & (img[..., 0] < 120)  # the tool is drawn blue
    assert blue.sum() > 10


def test_scene_image_saved(tmp_path):
    out = tmp_path / "scene.png"
    render_scene_image(HAMMER, "hammering_nail", out)
    assert out.stat().st_size > 1000
