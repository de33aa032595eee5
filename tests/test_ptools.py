import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ptool.errors import PtoolError
from ptool.geometry.extraction import extract_ptools
from ptool.io import Cloud, sample_surface
from ptool.geometry.ptool import (VECTOR_LOWER, VECTOR_NAMES, VECTOR_UPPER, PTool, euler_zyz,
                          render_ptool, validate_vector)
from ptool.geometry.superquadric import inside_outside

# A hammer-like p-tool: a handle, and a head across its top end.
HAMMER = np.array([0.012, 0.015, 0.1, 0.4, 1.0, 0.1, 0.0,
                   0.015, 0.02, 0.05, 0.3, 0.5, 0.0, 0.0,
                   0.0, 0.0, 0.12, 0.0, -np.pi / 2, 0.0, 0.5])


def random_vectors(n, seed=0):
    rng = np.random.default_rng(seed)
    v = rng.uniform(VECTOR_LOWER, VECTOR_UPPER, size=(n, 21))
    v[:, 18] = rng.uniform(-np.pi + 0.05, -0.05, n)  # away from gimbal lock
    return v


def test_vector_round_trip():
    for v in random_vectors(50):
        assert_allclose(PTool.from_vector(v).to_vector(), v, atol=1e-9)


def test_ptool_round_trip_keeps_the_geometry():
    rotation = Rotation.random(random_state=3).as_matrix()
    p = PTool.from_vector(np.r_[HAMMER[:17], euler_zyz(rotation), 0.5], "superquadric",
                          "superparaboloid")
    q = PTool.from_vector(p.to_vector(), p.grasp.kind, p.action.kind)
    assert_allclose(q.action.rotation, rotation, atol=1e-12)
    assert q.action.kind == "superparaboloid"
    assert len(VECTOR_NAMES) == 21


def test_euler_convention_matches_the_authors_range():
    angles = euler_zyz(Rotation.from_euler("y", np.pi).as_matrix())
    assert_allclose(np.abs(angles), np.pi, atol=1e-9)  # the authors' (-pi, -pi, -pi)
    for i in range(20):
        rotation = Rotation.random(random_state=i).as_matrix()
        angles = euler_zyz(rotation)
        assert -np.pi <= angles[1] <= 0
        assert_allclose(Rotation.from_euler("ZYZ", angles).as_matrix(), rotation, atol=1e-9)


@pytest.mark.parametrize("vector, message", [
    (np.zeros(25), "drop columns 7, 8, 16, 17"),
    (np.zeros(20), "21 numbers"),
    (np.r_[HAMMER[:20], np.nan], "NaN"),
    (np.r_[0.6, HAMMER[1:]], "grasp_a1_m"),
    (np.r_[HAMMER[:20], 2.0], "mass_kg"),
    (np.r_[HAMMER[:3], 0.05, HAMMER[4:]], "grasp_e1"),
    ("hammer", "21 numbers"),
])
def test_malformed_or_out_of_range_vectors_raise(vector, message):
    with pytest.raises(PtoolError, match=message):
        validate_vector(vector)


def test_grasp_must_be_canonical():
    p = PTool.from_vector(HAMMER)
    with pytest.raises(PtoolError, match="canonical"):
        PTool(p.action, p.grasp, 0.5)


def test_render_gives_one_convex_mesh_per_part_on_its_surface():
    p = PTool.from_vector(HAMMER)
    rendered = render_ptool(p, n=800)
    assert set(np.unique(rendered.part)) == {0, 1}
    for index, sq in enumerate((p.grasp, p.action)):
        vertices, faces = rendered.part_mesh(index)
        assert faces.min() == 0 and faces.max() == len(vertices) - 1
        assert_allclose(inside_outside(sq, vertices), 1.0, atol=1e-6)
        tri = vertices[faces] - vertices.mean(axis=0)
        assert (np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) > 0).all()
    assert len(rendered.faces) == sum(len(rendered.part_mesh(i)[1]) for i in (0, 1))


def test_render_sample_fit_reproduces_the_ptool():
    p = PTool.from_vector(HAMMER)
    rendered = render_ptool(p, n=3000)
    cloud = sample_surface(Cloud(rendered.vertices, faces=rendered.faces,
                                 segments=rendered.part), 4000, seed=1)
    # Place the sampled tool anywhere: extraction must undo the placement.
    rotation = Rotation.random(random_state=5).as_matrix()
    placed = Cloud(cloud.points @ rotation.T + [0.3, -0.2, 0.9], segments=cloud.segments)
    table = extract_ptools(placed, mass_kg=0.5).table
    row = table[(table.grasp_segment == 0) & (table.action_segment == 1)
                & (table.reorientation == "z+")].iloc[0]
    got = row[list(VECTOR_NAMES)].to_numpy(float)
    assert_allclose(got[[0, 1, 2, 7, 8, 9]], HAMMER[[0, 1, 2, 7, 8, 9]], rtol=0.05)
    assert_allclose(got[[3, 4, 10, 11]], HAMMER[[3, 4, 10, 11]], atol=0.15)
    assert_allclose(got[[5, 6]], HAMMER[[5, 6]], atol=0.1)
    assert_allclose(got[14:17], HAMMER[14:17], atol=0.003)
    fitted = Rotation.from_euler("ZYZ", got[17:20]).as_matrix()
    truth = Rotation.from_euler("ZYZ", HAMMER[17:20]).as_matrix()
    assert_allclose(np.abs(np.diag(fitted.T @ truth)), 1.0, atol=0.01)  # same axes, up to sign
    assert got[20] == 0.5
