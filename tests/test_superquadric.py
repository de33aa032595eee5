import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ptool.errors import PtoolError
from ptool.geometry.superquadric import Superquadric, inside_outside, sample_superquadric, superquadric_mesh

PLACED = dict(rotation=Rotation.from_euler("xyz", [0.3, -0.7, 1.1]).as_matrix(),
              center=np.array([0.4, -0.1, 0.9]))


def test_samples_lie_on_the_surface_of_a_placed_tapered_superquadric():
    sq = Superquadric("superquadric", [0.02, 0.03, 0.08], [0.7, 1.2], [0.3, -0.2], **PLACED)
    f = inside_outside(sq, sample_superquadric(sq, 2000, seed=1))
    assert_allclose(f, 1.0, atol=0.02)


def test_samples_lie_on_a_superparaboloid_between_apex_and_rim():
    sq = Superquadric("superparaboloid", [0.04, 0.05, 0.03], [0.5, 1.0], **PLACED)
    points = sample_superquadric(sq, 2000, seed=2)
    assert_allclose(inside_outside(sq, points), 0.0, atol=2e-3)
    height = sq.to_local(points)[:, 2]
    assert height.min() >= -1e-9 and height.max() <= 0.03 + 1e-9


def test_sampling_is_even_by_area_not_crowded_at_the_poles():
    # On a sphere the cap z > 0.9 r holds 5 % of the area; parametric sampling puts ~14 % there.
    sphere = Superquadric("superquadric", [0.05, 0.05, 0.05], [1.0, 1.0])
    z = sample_superquadric(sphere, 20000, seed=3)[:, 2]
    assert abs(np.mean(z > 0.045) - 0.05) < 0.006
    # A 4 x 4 x 2 cm box's top face holds a quarter of its area.
    box = Superquadric("superquadric", [0.02, 0.02, 0.01], [0.1, 0.1])
    z = sample_superquadric(box, 20000, seed=4)[:, 2]
    area_top = 0.04 * 0.04
    area_total = 2 * (0.04 * 0.04 + 2 * 0.04 * 0.02)
    assert abs(np.mean(z > 0.0098) - area_top / area_total) < 0.03


def test_sampling_is_seeded():
    sq = Superquadric("superquadric", [0.02, 0.03, 0.08], [0.5, 1.0])
    assert_allclose(sample_superquadric(sq, 100, seed=7), sample_superquadric(sq, 100, seed=7))
    assert not np.allclose(sample_superquadric(sq, 100, seed=7), sample_superquadric(sq, 100, seed=8))


def test_mesh_is_a_closed_outward_hull_with_the_ellipsoid_volume():
    a = np.array([0.02, 0.03, 0.05])
    sq = Superquadric("superquadric", a, [1.0, 1.0], **PLACED)
    vertices, faces = superquadric_mesh(sq, 2000)
    assert_allclose(inside_outside(sq, vertices), 1.0, atol=1e-6)
    tri = vertices[faces] - sq.center
    signed_volume = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6
    assert_allclose(signed_volume, 4 / 3 * np.pi * a.prod(), rtol=0.03)
    edges = np.sort(np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    assert (np.unique(edges, axis=0, return_counts=True)[1] == 2).all()  # watertight


def test_superparaboloid_mesh_is_an_open_bowl():
    sq = Superquadric("superparaboloid", [0.04, 0.04, 0.03], [0.5, 1.0])
    vertices, faces = superquadric_mesh(sq, 1000)
    on_rim = vertices[:, 2] > 0.03 * (1 - 1e-9)
    assert on_rim.sum() > 20
    assert not on_rim[faces].all(axis=1).any()
    edges = np.sort(np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 1).sum() >= on_rim.sum() - 1  # the rim is an open boundary


def test_taper_follows_the_reference_formula():
    # x = x' / (kx z / a3 + 1): at z = a3 the tapered half-width is a1 (1 + kx).
    sq = Superquadric("superquadric", [0.02, 0.03, 0.08], [1.0, 1.0], [0.5, 0.0])
    widened = np.array([[0.02 * 1.5, 0.0, 0.0]])
    assert inside_outside(sq, widened)[0] > 1.0  # at z = 0 the half-width is a1 only
    near_top = np.array([[0.02 * (1 + 0.5 * 0.6) * 0.8, 0.0, 0.08 * 0.6]])
    assert_allclose(inside_outside(sq, near_top), 0.8 ** 2 + 0.6 ** 2, rtol=1e-9)


@pytest.mark.parametrize("kwargs, message", [
    (dict(kind="cube", scale=[1, 1, 1], shape=[1, 1]), "unknown part kind"),
    (dict(kind="superquadric", scale=[1, 1], shape=[1, 1]), "shape (3,)"),
    (dict(kind="superquadric", scale=[1, -1, 1], shape=[1, 1]), "positive"),
    (dict(kind="superquadric", scale=[1, 1, 1], shape=[1, np.nan]), "NaN"),
    (dict(kind="superquadric", scale=[1, 1, 1], shape=[1, 1], rotation=np.diag([1, 1, -1])),
     "proper rotation"),
])
def test_invalid_parts_raise_ptool_error(kwargs, message):
    with pytest.raises(PtoolError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Superquadric(**kwargs)
