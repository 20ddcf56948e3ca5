"""Scan matching on synthetic floor plans: scans ray-cast from a known pose, matched from a pose odometry got wrong."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from intentionnet_common.geometry import Pose2D, wrap_angle
from intentionnet_localiser.scan_matcher import ScanMatchConfig, WallDistanceField, match_scan, scan_points

RESOLUTION = 0.05


def floor_plan(free_rects: list[tuple[float, float, float, float]], size_m: float = 30.0) -> SimpleNamespace:
    """A grid with walls everywhere but the given (x0, y0, x1, y1) rectangles, origin at (0, 0)."""
    cells = int(size_m / RESOLUTION)
    free = np.zeros((cells, cells), bool)
    for x0, y0, x1, y1 in free_rects:
        free[int(y0 / RESOLUTION):int(y1 / RESOLUTION), int(x0 / RESOLUTION):int(x1 / RESOLUTION)] = True
    return SimpleNamespace(resolution=RESOLUTION, origin=(0.0, 0.0), free=free, unknown=np.zeros_like(free))


def ray_cast(grid, pose: Pose2D, beams: int = 270, range_max: float = 12.0, noise_m: float = 0.0,
             seed: int = 0, box: tuple[float, float, float, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A 270-degree scan from POSE by marching along each beam (and a box the map does not show, if any)."""
    angles = np.linspace(-0.75 * math.pi, 0.75 * math.pi, beams)
    steps = np.arange(0.0, range_max, RESOLUTION / 4)
    heading = pose.yaw + angles[:, None]
    x, y = pose.x + steps * np.cos(heading), pose.y + steps * np.sin(heading)
    rows = np.clip((y / RESOLUTION).astype(int), 0, grid.free.shape[0] - 1)
    cols = np.clip((x / RESOLUTION).astype(int), 0, grid.free.shape[1] - 1)
    blocked = ~grid.free[rows, cols]
    if box is not None:
        blocked |= (x >= box[0]) & (x <= box[2]) & (y >= box[1]) & (y <= box[3])
    ranges = np.where(blocked.any(axis=1), steps[np.argmax(blocked, axis=1)], np.inf)
    return angles, ranges + np.random.default_rng(seed).normal(0.0, noise_m, beams)


def error(a: Pose2D, b: Pose2D) -> tuple[float, float]:
    """(metres, radians) between two poses."""
    return math.hypot(a.x - b.x, a.y - b.y), abs(wrap_angle(a.yaw - b.yaw))


# An L of two 2.4 m corridors meeting in a 4 m room, with a door-sized side passage.
L_PLAN = [(2.0, 10.0, 20.0, 12.4), (16.0, 8.0, 20.0, 16.0), (17.6, 16.0, 20.0, 27.0), (8.0, 12.4, 9.0, 15.0)]


@pytest.mark.parametrize('offset', [(0.25, -0.15, 0.04), (-0.2, 0.2, -0.05), (0.1, 0.3, 0.0)])
def test_a_scan_in_a_room_with_corners_puts_a_drifted_pose_back(offset):
    grid = floor_plan(L_PLAN)
    field = WallDistanceField(grid)
    truth = Pose2D(17.5, 11.0, 0.4)
    angles, ranges = ray_cast(grid, truth, noise_m=0.02)
    prior = Pose2D(truth.x + offset[0], truth.y + offset[1], truth.yaw + offset[2])
    pose = prior
    for _ in range(3):       # a few scans at the same place after 10 m without a match (odometry may be 0.55 m off)
        match = match_scan(field, pose, scan_points(angles, ranges, ScanMatchConfig()), travelled_m=10.0)
        assert match.accepted, match.reason
        pose = match.pose
    metres, radians = error(pose, truth)
    assert metres < 0.05 and radians < 0.01, (pose, truth)


def test_along_a_featureless_corridor_only_the_lateral_error_is_corrected():
    grid = floor_plan([(0.0, 10.0, 30.0, 12.4)])       # open at both ends beyond the scan's reach
    field = WallDistanceField(grid)
    truth = Pose2D(15.0, 11.2, 0.0)
    angles, ranges = ray_cast(grid, truth, range_max=10.0)
    prior = Pose2D(15.4, 11.5, 0.0)
    pose = prior
    for _ in range(5):
        pose = match_scan(field, pose, scan_points(angles, ranges, ScanMatchConfig()), travelled_m=10.0).pose
    assert abs(pose.y - truth.y) < 0.03                 # the walls place it across the corridor ...
    assert abs(pose.x - prior.x) < 0.05                 # ... and nothing moves it along: odometry's word stands


def test_people_and_boxes_the_plan_does_not_show_do_not_pull_the_pose():
    grid = floor_plan(L_PLAN)
    field = WallDistanceField(grid)
    truth = Pose2D(17.5, 11.0, 0.4)
    angles, ranges = ray_cast(grid, truth, box=(18.5, 12.5, 19.5, 13.5))
    pose = Pose2D(17.7, 10.9, 0.42)
    for _ in range(3):
        pose = match_scan(field, pose, scan_points(angles, ranges, ScanMatchConfig()), travelled_m=10.0).pose
    assert error(pose, truth)[0] < 0.05


def test_a_scan_that_sees_no_wall_leaves_the_pose_to_odometry():
    grid = floor_plan([(0.0, 0.0, 30.0, 30.0)])
    grid.free[:2, :2] = False                           # one wall corner, far out of range
    prior = Pose2D(15.0, 15.0, 0.0)
    angles, ranges = ray_cast(grid, prior)
    match = match_scan(WallDistanceField(grid), prior, scan_points(angles, ranges, ScanMatchConfig()))
    assert not match.accepted and match.pose == prior and 'fewer than' in match.reason


def test_a_correction_larger_than_odometry_can_be_off_is_refused():
    # 0.3 m off right after a match cannot be odometry's error: the match took something else for a wall.
    grid = floor_plan(L_PLAN)
    truth = Pose2D(17.5, 11.0, 0.4)
    angles, ranges = ray_cast(grid, truth)
    prior = Pose2D(17.8, 11.0, 0.4)
    points = scan_points(angles, ranges, ScanMatchConfig())
    match = match_scan(WallDistanceField(grid), prior, points, travelled_m=0.5)
    assert not match.accepted and match.pose == prior and 'beyond the limits (0.08 m' in match.reason
    assert match_scan(WallDistanceField(grid), prior, points, travelled_m=6.0).accepted   # 0.35 m after 6 m


def test_the_distance_field_is_signed_and_zero_on_wall_surfaces():
    field = WallDistanceField(floor_plan(L_PLAN))
    distance, gradient, on_map = field(np.array([[5.0, 11.2], [5.0, 12.4], [5.0, 13.0], [-1.0, 5.0]]))
    assert distance[0] == pytest.approx(1.2, abs=0.03) and gradient[0, 1] == pytest.approx(0.0, abs=1e-6)
    assert abs(distance[1]) < 0.03 and distance[2] < 0.0
    assert on_map.tolist() == [True, True, True, False] and distance[3] == math.inf


def test_a_map_without_walls_is_refused_by_name():
    grid = floor_plan([(0.0, 0.0, 30.0, 30.0)])
    with pytest.raises(ValueError, match='no occupied or unknown cell'):
        WallDistanceField(grid)
