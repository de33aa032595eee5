"""Completing a one-sided scan: a convex segment gets its far side, a concave one stays open,
and a completed rolling pin's candidates are as thick as the pin."""
import numpy as np
import pytest

from ptool import PtoolError
from ptool.assessment.candidates import candidates
from ptool.assessment.completion import complete_segments
from ptool.io import Cloud

UP = (0.0, 0.0, 1.0)
RADIUS = 0.02


def seen_cylinder(n=2000, seed=0, below_deg=30.0):
    """A cylinder along x (radius 2 cm, axis at z = 0.1 m) as a camera above sees it: the top
    and the sides down to ``below_deg`` under the axis, outward normals."""
    rng = np.random.default_rng(seed)
    t = np.radians(rng.uniform(-below_deg, 180 + below_deg, n))
    x = rng.uniform(-0.15, 0.15, n)
    normals = np.column_stack([np.zeros(n), np.cos(t), np.sin(t)])
    return np.column_stack([x, RADIUS * normals[:, 1], 0.1 + RADIUS * normals[:, 2]]), normals


def seen_bowl(n=2000, seed=0):
    """A hemispherical bowl's inside (radius 6 cm, rim at z = 0.06 m) seen from above,
    normals towards the camera (into the bowl)."""
    u = np.random.default_rng(seed).normal(size=(n, 3))
    u[:, 2] = -np.abs(u[:, 2])
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return 0.06 * u + [0.0, 0.0, 0.06], -u


def test_a_seen_half_cylinder_is_mirrored_through_its_axis():
    points, normals = seen_cylinder()
    done, labels = complete_segments(points, normals, np.zeros(len(points), int), UP)
    assert len(done) == 2 * len(points) and np.all(labels == 0)
    assert np.allclose(done[: len(points)], points)
    z = done[:, 2]
    assert z.min() == pytest.approx(0.1 - RADIUS, abs=0.002)
    assert z.max() == pytest.approx(0.1 + RADIUS, abs=1e-9)


def test_a_bowls_inside_stays_open_and_segments_are_completed_apart():
    bowl, bowl_normals = seen_bowl()
    pin, pin_normals = seen_cylinder()
    points, normals = np.vstack([bowl, pin + [0.3, 0, 0]]), np.vstack([bowl_normals, pin_normals])
    labels = np.repeat([0, 1], [len(bowl), len(pin)])
    done, done_labels = complete_segments(points, normals, labels, UP)
    assert np.sum(done_labels == 0) == len(bowl)
    assert np.sum(done_labels == 1) == 2 * len(pin)


def test_a_flat_blade_seen_face_on_stays_thin():
    rng = np.random.default_rng(1)
    blade = np.column_stack([rng.uniform(0, 0.1, 500), rng.uniform(0, 0.03, 500),
                             0.01 + 2e-4 * rng.normal(size=500)])
    normals = np.tile([0.0, 0.0, 1.0], (500, 1))
    done, _ = complete_segments(blade, normals, np.zeros(500, int), UP)
    assert np.ptp(done[:, 2]) < 3e-3


@pytest.mark.parametrize("view", [(0, 0, 0), (np.nan, 0, 1), (1, 0)])
def test_a_view_that_is_not_a_direction_is_refused(view):
    points, normals = seen_cylinder(50)
    with pytest.raises(PtoolError, match="not a direction"):
        complete_segments(points, normals, np.zeros(50, int), view)


def test_a_completed_rolling_pin_fits_as_thick_as_the_pin():
    points, normals = seen_cylinder(3000)
    halves = (points[:, 0] > 0).astype(int)
    table = candidates(Cloud(points, normals), 0.3, halves, name="pin", view=UP).table
    thinnest = table[["grasp_a1_m", "grasp_a2_m", "grasp_a3_m"]].min(axis=1)
    assert thinnest[table.labeling == 0].median() == pytest.approx(RADIUS, rel=0.15)
