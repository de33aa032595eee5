"""The lifting world: an unlifted pancake scores 0, a pinch is no lift, the handle passes through."""
import numpy as np

from ptool.sim import lifting
from ptool.sim.tool_body import tool_geometry
from ptool.sim.world import TABLE_TOP_Z, new_client
from sim_tools import BLADE, SPATULA, ptool


def _flat_pancake(z):
    xy = np.random.default_rng(0).uniform(-0.04, 0.04, (17, 2))
    return np.c_[xy, np.full(17, z)]


def test_pancake_score_zero_below_half_the_lift():
    z0 = TABLE_TOP_Z + lifting.SPHERE_R
    expected = z0 + lifting.LIFT_M
    assert lifting.pancake_score(_flat_pancake(expected), expected, expected) == 3.0
    low = z0 + 0.45 * lifting.LIFT_M  # rose less than half the lift
    assert lifting.pancake_score(_flat_pancake(low), low, expected) == 0.0
    high = z0 + 0.55 * lifting.LIFT_M
    assert lifting.pancake_score(_flat_pancake(high), high, expected) > 0.0


def _run(tool):
    c = new_client(lifting.DT_S, lifting.SOLVER_ITERATIONS)
    try:
        return lifting.run(c, tool_geometry(tool), np.random.default_rng(0), jitter=0.0)[:2]
    finally:
        c.disconnect()


# a square-edged block 2 cm thick: it cannot get under the 6 mm spheres and only pushes the
# pancake against the back wall.  (The 4 mm square-edged SPATULA is a knife-edge case: it
# pinched the pancake, 0, on the machine this test was written on, and lifts it, 2.75, on another
# whose fits and contacts differ in the last digits.)
BLOCK = ptool(grasp=(0.01, 0.01, 0.1), action=(0.05, 0.045, 0.01), vec=(0, 0, 0.16), mass=0.2,
              ashape=(0.1, 0.1))


def test_thin_blade_lifts_and_a_block_that_cannot_get_under_does_not():
    """The 2 mm blade slides under the pancake and lifts it; a pancake pushed against the wall
    and not lifted half the way scores 0."""
    assert _run(BLADE)[0] > 2.0
    assert _run(BLOCK) == (0.0, "")


def test_grasp_part_does_not_touch_the_pancake():
    c = new_client(lifting.DT_S, lifting.SOLVER_ITERATIONS)
    try:
        geom = tool_geometry(SPATULA)
        _, _, scene = lifting.run(c, geom, np.random.default_rng(0), jitter=0.0, visual=True)
        rig, pancake = scene["rig"], scene["targets"][0]
        links = dict(zip(rig.tool_links, geom.piece_part))
        for owner in ("grasp", "action"):
            link = next(k for k, o in links.items() if o == owner)
            pos = c.getLinkState(rig.body, link)[0]
            c.resetBasePositionAndOrientation(pancake, pos, (0, 0, 0, 1))
            c.performCollisionDetection()
            touching = {cp[3] for cp in c.getContactPoints(bodyA=rig.body, bodyB=pancake)}
            assert any(links[k] == owner for k in touching) == (owner == "action")
    finally:
        c.disconnect()


def test_jitter_keeps_yaw_and_roll_but_not_pitch():
    from scipy.spatial.transform import Rotation

    from ptool.sim.placement import jitter_rotation

    for seed in range(20):
        felt_rng, full_rng = np.random.default_rng(seed), np.random.default_rng(seed)
        felt = Rotation.from_matrix(lifting.felt_jitter(felt_rng, 2.0))
        full = Rotation.from_matrix(jitter_rotation(full_rng, 2.0))
        assert abs(felt.as_rotvec()[1]) < 1e-12
        assert np.allclose(felt.as_rotvec()[[0, 2]], full.as_rotvec()[[0, 2]])
        assert felt_rng.random() == full_rng.random()   # a trial's other draws are unchanged
