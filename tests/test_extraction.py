import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ptool.errors import PtoolError
from ptool.geometry.extraction import (REORIENTATIONS, TABLE_COLUMNS, cloud_to_ptool, extract_all,
                              extract_ptools, fit_key, segment_samples)
from ptool.io import Cloud
from ptool.geometry.ptool import VECTOR_NAMES
from ptool.geometry.superquadric import Superquadric, sample_superquadric

PLACEMENT = (Rotation.random(random_state=1).as_matrix(), np.array([0.5, -0.2, 0.8]))
HANDLE = Superquadric("superquadric", [0.015, 0.02, 0.1], [0.3, 1.0])
HEAD = Superquadric("superquadric", [0.02, 0.025, 0.06], [0.2, 0.5], [0.0, 0.0],
                    Rotation.from_euler("y", 90, degrees=True).as_matrix(), [0.0, 0.0, 0.13])


def two_part_tool(ids=(3, 7)):
    """A hammer-like cloud (handle segment ids[0], head ids[1]) placed by PLACEMENT."""
    rotation, translation = PLACEMENT
    points = np.vstack([sample_superquadric(HANDLE, 1500, 0), sample_superquadric(HEAD, 1000, 1)])
    return points @ rotation.T + translation, np.repeat(ids, [1500, 1000])


@pytest.fixture(scope="module")
def hammer():
    points, segments = two_part_tool()
    return points, segments, extract_ptools(points, segments, mass_kg=0.5, name="hammer")


def test_both_role_assignments_with_their_provenance(hammer):
    _, _, result = hammer
    table = result.table
    assert list(table.columns) == list(TABLE_COLUMNS)
    assert set(zip(table.grasp_segment, table.action_segment)) == {(3, 7), (7, 3)}
    assert (table.cloud == "hammer").all() and (table.mass_kg == 0.5).all()
    assert len(result.ptools) == len(table)
    for _, row in table[table.reorientation == "z+"].iterrows():
        grasp = HANDLE if row.grasp_segment == 3 else HEAD
        action = HEAD if row.grasp_segment == 3 else HANDLE
        assert_allclose(row[["grasp_a1_m", "grasp_a2_m", "grasp_a3_m"]].to_numpy(float),
                        grasp.scale, rtol=0.03)
        assert_allclose(row[["action_a1_m", "action_a2_m", "action_a3_m"]].to_numpy(float),
                        action.scale, rtol=0.03)
        # The centres are 0.13 m apart, along the handle's axis for the handle as grasp.
        vector = row[["vector_x_m", "vector_y_m", "vector_z_m"]].to_numpy(float)
        assert_allclose(np.linalg.norm(vector), 0.13, atol=0.002)
        assert vector[2] >= 0 and vector[0] >= -1e-9  # canonical side of the grasp frame
    handle_row = table[(table.grasp_segment == 3) & (table.reorientation == "z+")].iloc[0]
    assert_allclose(handle_row[["vector_x_m", "vector_y_m"]].to_numpy(float), 0.0, atol=0.002)
    assert result.failures.empty


def test_transform_maps_the_cloud_onto_the_canonical_frame(hammer):
    points, segments, result = hammer
    for _, row in result.table[result.table.reorientation == "z+"].iterrows():
        transform = cloud_to_ptool(row)
        assert_allclose(transform[:3, :3] @ transform[:3, :3].T, np.eye(3), atol=1e-9)
        local = points @ transform[:3, :3].T + transform[:3, 3]
        grasp_points = local[segments == row.grasp_segment]
        action_points = local[segments == row.action_segment]
        # grasp centred at the origin with its long axis on z; action centre at the vector
        assert_allclose(0.5 * (grasp_points.min(0) + grasp_points.max(0)), 0.0, atol=0.002)
        assert np.argmax(np.ptp(grasp_points, axis=0)) == 2 or row.grasp_segment == 7
        vector = row[["vector_x_m", "vector_y_m", "vector_z_m"]].to_numpy(float)
        assert_allclose(0.5 * (action_points.min(0) + action_points.max(0)), vector, atol=0.002)


def test_reorientations_are_90_degree_turns_of_the_action_part(hammer):
    _, _, result = hammer
    table, ptools = result.table, result.ptools
    names = dict(REORIENTATIONS)
    for grasp_id in (3, 7):
        rows = table.index[table.grasp_segment == grasp_id]
        base = ptools[rows[table.loc[rows, "reorientation"].tolist().index("z+")]]
        assert len(rows) >= 2  # the z+ and z- descriptions are exact symmetries: both kept
        for i in rows:
            turn = names[table.loc[i, "reorientation"]]
            assert_allclose(ptools[i].action.rotation, base.action.rotation @ turn, atol=1e-9)
            assert_allclose(np.sort(ptools[i].action.scale), np.sort(base.action.scale))
            assert table.loc[i, "action_reoriented_error"] <= 2.0 * table.loc[i, "action_error"]


def test_single_segment_cloud_gives_one_ptool_of_that_part():
    points = sample_superquadric(HANDLE, 800, 2)
    result = extract_ptools(Cloud(points), mass_kg=0.2)
    assert len(result.table) == 1
    row = result.table.iloc[0]
    assert_allclose(row[list(VECTOR_NAMES[14:20])].to_numpy(float), 0.0, atol=1e-9)
    assert_allclose(row[list(VECTOR_NAMES[0:7])].to_numpy(float),
                    row[list(VECTOR_NAMES[7:14])].to_numpy(float))


def test_degenerate_segment_is_recorded_and_skipped():
    points, segments = two_part_tool()
    points = np.vstack([points, np.zeros((4, 3))])
    segments = np.r_[segments, [9, 9, 9, 9]]
    result = extract_ptools(Cloud(points, segments=segments), mass_kg=0.5)
    assert result.failures[["segment", "n_points"]].values.tolist() == [[9, 4]]
    assert "too few points" in result.failures.reason.iloc[0]
    assert 9 not in set(result.table.grasp_segment) | set(result.table.action_segment)
    assert len(result.table) > 0


def test_bad_mass_raises_and_extract_all_records_it():
    points, segments = two_part_tool()
    with pytest.raises(PtoolError, match="mass"):
        extract_ptools(points, segments, mass_kg=-1.0)
    table, failures = extract_all([("heavy", points, segments, 5.0)], max_workers=1)
    assert table.empty
    assert failures.cloud.tolist() == ["heavy"] and "mass" in failures.reason.iloc[0]


def test_extract_all_in_two_processes_matches_one_process(hammer):
    _, _, result = hammer
    points, segments = two_part_tool()
    single = sample_superquadric(HEAD, 500, 3)
    clouds = [("hammer", points, segments, 0.5), ("head", single, None, 0.1)]
    table, failures = extract_all(clouds, seed=0, max_workers=2)
    assert failures.empty
    assert table.cloud.tolist() == ["hammer"] * len(result.table) + ["head"]
    pd.testing.assert_frame_equal(table[table.cloud == "hammer"].reset_index(drop=True),
                                  result.table)


def test_a_cache_fits_each_segment_once_and_changes_nothing(hammer):
    points, segments, result = hammer
    cache = {}
    first = extract_ptools(points, segments, mass_kg=0.5, name="hammer", cache=cache)
    assert set(cache) == {fit_key(p, 0, 2.0) for p in segment_samples(points, segments).values()}
    # Relabelled segments are the same points: both fits come from the cache.
    cache = {key: (value[0], value[1][:1]) for key, value in cache.items()}
    again = extract_ptools(points, segments + 1, mass_kg=0.5, name="hammer", cache=cache)
    assert (again.table.reorientation == "z+").all() and len(again.table) == 2
    pd.testing.assert_frame_equal(first.table, result.table)


def test_max_error_keeps_the_rows_within_it_and_stops_fitting_when_none_can_be(hammer):
    points, segments, result = hammer
    handle, head = result.fits[3].error, result.fits[7].error
    kept = extract_ptools(points, segments, mass_kg=0.5, name="hammer", max_error=max(handle, head))
    pd.testing.assert_frame_equal(kept.table, result.table)
    # The handle (segment 3, fitted first) over the limit: no p-tool can be made, the head is
    # never fitted.
    none = extract_ptools(points, segments, mass_kg=0.5, name="hammer", max_error=0.5 * handle)
    assert none.table.empty and list(none.fits) == [3]
