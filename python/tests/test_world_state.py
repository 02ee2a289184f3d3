"""rigsense.world bindings: WorldState, snapshots, the primitives and their layouts, bad input."""
import math

import numpy as np
import pytest

from rigsense.world import Plane, PrimitiveOptions, Region, SoundDirection, WorldState, primitives


def skeleton(elevation_deg=90.0, azimuth_deg=0.0):
    """Joints (10, 3), y up, the child facing -z; the right upper arm at the given F2 angles."""
    j = np.zeros((10, 3))
    j[0] = [0, 0.1, 0.8]
    j[1] = j[0] + [0, 0.25, 0]
    j[2] = j[0] - [0.15, 0, 0]
    j[6] = j[0] + [0.15, 0, 0]
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    up, out, fwd = np.array([0, 1.0, 0]), np.array([1.0, 0, 0]), np.array([0, 0, -1.0])
    j[3] = j[2] + 0.25 * -up
    j[7] = j[6] + 0.25 * (-math.cos(e) * up + math.sin(e) * (math.cos(a) * out + math.sin(a) * fwd))
    j[4], j[5], j[8], j[9] = j[3] - [0, 0.2, 0], j[3] - [0, 0.25, 0], j[7] - [0, 0.2, 0], j[7] - [0, 0.25, 0]
    return j


def test_arm_angles_match_their_construction():
    world = WorldState()
    for e, a in [(30, 10), (90, 45), (150, -60)]:
        world.set_skeleton(1.0, skeleton(e, a))
        layout = primitives.getArmAngle(world).encode()
        assert layout.shape == (4,)
        np.testing.assert_allclose(layout[0], 0.0, atol=1e-9)   # left arm hangs straight down
        np.testing.assert_allclose(layout[2:], [e, a], atol=1e-9)


def test_snapshot_is_consistent_and_immutable():
    world = WorldState()
    world.set_head(1.0, [0.1, 0.2, 0.8])
    before = world.snapshot()
    world.set_head(2.0, [0.0, 0.0, 0.5])
    np.testing.assert_allclose(before.head_in_world, [0.1, 0.2, 0.8])
    assert before.sequence == 1 and world.snapshot().sequence == 2
    assert before.gaze is None                      # not valid -> None
    np.testing.assert_allclose(primitives.getHead(before).encode(), [0.1, 0.2, 0.8])


def test_mutual_gaze_sound_objects_and_plane():
    world = WorldState()
    world.set_robot_head(0.0, [0.0, 0.35, -0.25])
    origin = np.array([0.05, 0.33, 0.9])
    world.set_gaze(0.0, origin, np.array([0.0, 0.35, -0.25]) - origin)
    assert primitives.checkMutualGaze(world).encode().tolist() == [1.0]
    world.set_gaze(0.1, origin, [0.0, -1.0, 0.0])
    assert primitives.checkMutualGaze(world).encode().tolist() == [0.0]

    world.set_sound(0.2, SoundDirection(math.radians(12.0), 0.0, level_db=-20.0))
    heard = primitives.getSoundDirection(world)
    assert heard.side == "right"
    np.testing.assert_allclose(heard.encode(), [12.0, 0.0])
    assert not primitives.getSoundDirection(world, threshold_db=-10.0)

    world.set_table(0.0, [[-0.5, -0.05, 0.3], [0.5, -0.05, 0.3], [0.0, -0.05, 0.7]])
    world.set_objects(0.3, [4, 9], [[-0.15, -0.02, 0.5], [0.16, -0.02, 0.5]])
    slots = primitives.getObjects(world).encode()
    np.testing.assert_allclose(slots, [-0.15, -0.02, 0.5, 1, 0.16, -0.02, 0.5, 1])
    inside = primitives.getObjects(world, region=Region([0, -1, 0], [1, 1, 1])).encode()
    np.testing.assert_allclose(inside, [1, 0.16, -0.02, 0.5])
    np.testing.assert_allclose(primitives.getObjectTableDistance(world, [0.16, -0.02, 0.5]).encode(), [0.03])
    assert primitives.identifyObject(world, [0.15, -0.02, 0.51]).id == 9

    world.set_head(0.4, origin)
    world.set_head_pose(0.4, np.diag([1.0, -1.0, -1.0]))    # face straight towards the Kinect
    np.testing.assert_allclose(primitives.getHeadGaze(world).encode(), [0, 0, -1], atol=1e-12)
    floor = Plane([0, 0, 1.0], 0.0)                       # the plane z = 0 (the Kinect's front)
    np.testing.assert_allclose(primitives.getHeadGaze(world, plane=floor).encode(), [0.05, 0.33, 0.0])


def test_bad_input_raises_value_error_naming_the_argument():
    world = WorldState()
    with pytest.raises(ValueError, match="joints"):
        world.set_skeleton(0.0, np.zeros((9, 3)))
    with pytest.raises(ValueError, match="timestamp_s"):
        world.set_head(float("nan"), [0, 0, 0])
    with pytest.raises(ValueError, match="unknown option"):
        PrimitiveOptions(not_an_option=1)
    with pytest.raises(ValueError, match="hand"):
        primitives.trackHand(world, "middle")
    with pytest.raises(ValueError, match="entry"):
        world.invalidate("nothing", 0.0)


def test_the_childs_head_is_where_people_last_saw_it_while_no_sensor_sees_it():
    world = WorldState()
    assert world.snapshot().child_head_in_world(0.0) is None
    child, adult = np.full((10, 3), [0.1, 0.2, 0.9]), np.full((10, 3), [-0.6, 0.3, 1.0])
    world.set_people(10.0, [2, 1], [adult, child], child_id=1)
    np.testing.assert_allclose(world.snapshot().child_head_in_world(10.2), [0.1, 0.2, 0.9])
    assert world.snapshot().child_head_in_world(10.6) is None  # older than fresh_s
    world.set_skeleton(10.1, np.full((10, 3), [0.12, 0.25, 0.95]))  # seen: its skeleton comes first
    np.testing.assert_allclose(world.snapshot().child_head_in_world(10.2), [0.12, 0.25, 0.95])
