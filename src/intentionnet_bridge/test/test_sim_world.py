"""The world built from a floor plan: walls where the grid is blocked, cameras that see the motion, collisions."""

import math

import mujoco
import numpy as np
import pytest

from intentionnet_bridge.sim import SimWorld, SpotSim, WorldError
from intentionnet_bridge.sim.world import ROBOT_GROUP
from intentionnet_common.geometry import Pose2D


@pytest.fixture(scope='module')
def world(floor_plan):
    return SimWorld.from_grid(floor_plan, seed=4)


@pytest.fixture
def sim(world, floor_plan):
    robot = SpotSim(world)
    robot.reset(floor_plan.map_id, Pose2D(3.0, 6.0, 0.0))
    yield robot
    robot.close()


def _ray_distance(world: SimWorld, start: np.ndarray, direction: np.ndarray) -> float:
    """Distance along a horizontal ray to the first visible world geom (robot excluded)."""
    mujoco.mj_kinematics(world.model, world.data)
    groups = np.ones(6, np.uint8)
    groups[ROBOT_GROUP] = 0
    geom = np.zeros(1, np.int32)
    return mujoco.mj_ray(world.model, world.data, start, direction, groups, 1, -1, geom)


def test_walls_stand_where_the_grid_is_blocked(world, floor_plan):
    """Rays from sampled free cells towards +x meet a wall face exactly where the grid turns blocked."""
    rng = np.random.default_rng(0)
    blocked = ~floor_plan.free
    rows, cols = np.nonzero(floor_plan.free)
    for index in rng.choice(len(rows), 40, replace=False):
        row, col = rows[index], cols[index]
        x, y = floor_plan.cell_to_world(row, col)
        first_blocked = col + int(np.argmax(blocked[row, col:]))
        expected = floor_plan.origin[0] + first_blocked * floor_plan.resolution - x
        for height in (0.3, 1.5, 2.4):
            distance = _ray_distance(world, np.array([x, y, height]), np.array([1.0, 0.0, 0.0]))
            assert distance == pytest.approx(expected, abs=floor_plan.resolution), (row, col, height)
    # and the collision layer agrees with the grid at sampled points
    layer = world.layers[floor_plan.map_id]
    points = rng.uniform([0, 0], [20, 12], (500, 2))
    cells = np.floor(points / 0.1).astype(int)
    assert np.array_equal(layer.collision.hits(points), blocked[cells[:, 1], cells[:, 0]])


def test_images_change_with_motion_and_differ_between_cameras(sim):
    left, center, right = sim.render()
    assert left.shape == center.shape == right.shape == (112, 112, 3) and left.dtype == np.uint8
    assert np.abs(left.astype(int) - right.astype(int)).mean() > 5
    assert np.abs(left.astype(int) - center.astype(int)).mean() > 5
    for _ in range(15):
        sim.step(1.0, 0.3)
    moved = sim.render()
    assert np.abs(moved[1].astype(int) - center.astype(int)).mean() > 5


def test_driving_into_a_wall_reports_the_contact_and_never_passes(sim, floor_plan):
    sim.reset(floor_plan.map_id, Pose2D(7.0, 2.5, 0.0))  # facing the wall at x = 9.9 m, below the door
    infos = [sim.step(1.5, 0.0) for _ in range(60)]
    hits = [info for info in infos if info.collision]
    assert hits and hits[0].contact == 'wall'
    _, pose, velocity = sim.ground_truth()
    assert 9.9 - 0.55 - 0.2 < pose.x < 9.9 - 0.55  # stopped in front of the wall, not through it
    assert np.allclose(velocity, 0.0)


def test_the_robot_drives_through_the_door(sim, floor_plan):
    sim.reset(floor_plan.map_id, Pose2D(7.0, 6.0, 0.0))
    for _ in range(50):
        assert not sim.step(1.0, 0.0).collision
    assert sim.ground_truth()[1].x > 11.0


def test_obstacles_collide_move_and_show(world, floor_plan):
    world = SimWorld.from_grid(floor_plan, seed=1, scenario={
        'obstacles': [{'name': 'crate', 'kind': 'box', 'position': [5.0, 6.0], 'size': [0.6, 0.6, 1.0]}],
        'pedestrians': [{'name': 'walker', 'path': [[15.0, 8.0], [15.0, 10.0]], 'speed': 1.0}]})
    sim = SpotSim(world)
    sim.reset(floor_plan.map_id, Pose2D(3.0, 6.0, 0.0))
    before = sim.render()[1]
    infos = [sim.step(1.0, 0.0) for _ in range(30)]
    assert any(info.contact == 'crate' for info in infos)
    assert sim.ground_truth()[1].x < 5.0 - 0.3 - 0.55 + 1e-6
    world.move_obstacle('crate', Pose2D(5.0, 3.0, 0.0))
    assert not np.array_equal(sim.render()[1], before)
    assert world.obstacles['walker'].pose.y > 8.0  # walked while the robot stepped
    # a pedestrian whose path runs through the robot waits in front of it
    sim.teleport(floor_plan.map_id, Pose2D(15.0, 9.5, 0.0))
    for _ in range(40):
        assert not sim.step(0.0, 0.0).collision
    assert world.obstacles['walker'].pose.y == pytest.approx(9.5 - 0.25 - 0.25, abs=0.15)
    with pytest.raises(WorldError, match='collides with crate'):
        sim.teleport(floor_plan.map_id, Pose2D(5.0, 3.0, 0.0))
    sim.close()


def test_an_intervention_sets_the_robot_down_where_it_can_turn(sim, floor_plan):
    beside_wall = Pose2D(5.0, 0.2 + 0.25 + 0.1, 0.0)   # 10 cm from the south wall (y = 0.2 m), facing along it
    assert sim.free_pose_near(floor_plan.map_id, beside_wall.x, beside_wall.y, 0.0) == beside_wall
    turn_clear = sim.free_pose_near(floor_plan.map_id, beside_wall.x, beside_wall.y, 0.0, room_to_turn=True)
    assert turn_clear.yaw == 0.0 and 0.2 + 0.6 < turn_clear.y < 1.2 and abs(turn_clear.x - 5.0) < 0.5
    sim.teleport(floor_plan.map_id, turn_clear)
    assert not any(sim.step(0.0, 1.0).collision for _ in range(40))   # a whole turn on the spot
    sim.teleport(floor_plan.map_id, beside_wall)
    assert any(sim.step(0.0, 1.0).collision for _ in range(40))


def test_scan_sees_walls_and_obstacles(sim, floor_plan):
    sim.reset(floor_plan.map_id, Pose2D(5.0, 6.0, 0.0))
    scan = sim.scan()
    ahead = int(round((0.0 - scan.angle_min) / scan.angle_increment))
    assert scan.ranges[ahead] > 6.0  # through the door towards the far wall at x = 19.8
    left = int(round((math.pi / 2 - scan.angle_min) / scan.angle_increment))
    assert scan.ranges[left] == pytest.approx(11.8 - 6.0, abs=0.1)


def test_bad_input_fails_clearly(floor_plan, sim):
    with pytest.raises(WorldError, match='unknown layer "nowhere"'):
        sim.reset('nowhere', Pose2D(1.0, 1.0, 0.0))
    with pytest.raises(WorldError, match='collides with wall'):
        sim.reset(floor_plan.map_id, Pose2D(10.0, 2.0, 0.0))
    with pytest.raises(ValueError, match='kind "sofa"'):
        SimWorld.from_grid(floor_plan, scenario={'obstacles': [{'kind': 'sofa', 'position': [1, 1]}]})


def test_open_ground_has_paving_where_the_mask_says_grass_elsewhere_and_no_ceiling(floor_plan):
    paved = np.zeros_like(floor_plan.free)
    paved[55:65, 10:150] = True   # a 1 m wide path along y = 6 m
    open_world = SimWorld.from_grid(floor_plan, seed=4, indoor=False, walkways=paved)
    down, up = np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])
    on_path = _ray_distance(open_world, np.array([3.0, 6.0, 1.0]), down)
    on_grass = _ray_distance(open_world, np.array([3.0, 7.5, 1.0]), down)
    assert on_path == pytest.approx(0.995, abs=1e-3) and on_grass == pytest.approx(1.0, abs=1e-3)
    assert _ray_distance(open_world, np.array([3.0, 6.0, 1.0]), up) == -1   # sky, not a ceiling
    assert _ray_distance(SimWorld.from_grid(floor_plan, seed=4), np.array([3.0, 6.0, 1.0]), up) > 0


def test_reseeding_repeats_the_odometry_errors_whatever_ran_before(sim, floor_plan):
    def drive(seed: int | None) -> Pose2D:
        if seed is not None:
            sim.reseed(seed)
        sim.reset(floor_plan.map_id, Pose2D(7.0, 6.0, 0.0))
        for _ in range(30):
            sim.step(1.0, 0.1)
        return sim.odometry()[0]

    first = drive(5)
    assert drive(None) != first           # the errors go on from where they were ...
    assert drive(5) == first              # ... unless they restart from a seed
