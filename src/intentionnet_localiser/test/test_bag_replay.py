"""A real Nav2 run (TurtleBot, ../shared/data/bags/nav2_turtlebot.mcap) replayed through the localiser."""

from __future__ import annotations

import bisect
import itertools
import math
from pathlib import Path

import pytest

from intentionnet_common.geometry import Pose2D
from intentionnet_localiser.bag_odometry import read_poses
from intentionnet_localiser.localiser import ODOMETRY_MODE, Localiser

BAG = Path(__file__).resolve().parents[3].parent / 'shared' / 'data' / 'bags' / 'nav2_turtlebot.mcap'


def path_length(poses: list[Pose2D]) -> float:
    """Sum of the planar steps between consecutive poses."""
    return sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(poses))


@pytest.fixture(scope='module')
def replay() -> tuple[list[tuple[float, Pose2D]], list[tuple[float, Pose2D]], list[tuple[float, Pose2D]], Localiser]:
    """Anchor at AMCL's pose when odometry starts, then feed every odometry message."""
    odometry, amcl = read_poses(BAG, '/odom'), read_poses(BAG, '/amcl_pose')
    localiser = Localiser()
    start_stamp, start_pose = odometry[0]
    localiser.update_odometry(start_stamp, start_pose)
    amcl_stamps = [stamp for stamp, _ in amcl]
    localiser.anchor('nav2_map', amcl[max(0, bisect.bisect_right(amcl_stamps, start_stamp) - 1)][1], std_m=0.1)
    track = [(start_stamp, localiser.pose)]
    for stamp, pose in odometry[1:]:
        localiser.update_odometry(stamp, pose)
        track.append((stamp, localiser.pose))
    return odometry, amcl, track, localiser


def test_the_track_is_as_long_as_the_odometry_itself(replay):
    odometry, _, track, localiser = replay
    own_length = path_length([pose for _, pose in odometry])
    assert own_length > 30.0  # the run drives about 34 m
    assert path_length([pose for _, pose in track]) == pytest.approx(own_length, rel=1e-9)
    assert localiser.distance_since_anchor_m == pytest.approx(own_length, rel=1e-9)
    counters = localiser.counters
    assert (counters.odom_nan, counters.odom_out_of_order, counters.odom_resets) == (0, 0, 0)
    assert localiser.layer == 'nav2_map' and localiser.mode == ODOMETRY_MODE


def test_the_drift_against_amcl_stays_inside_the_reported_sigma(replay):
    _, amcl, track, localiser = replay
    stamps = [stamp for stamp, _ in track]
    errors = []
    for stamp, reference in amcl:
        if stamp < stamps[0]:
            continue
        pose = track[min(bisect.bisect_left(stamps, stamp), len(track) - 1)][1]
        errors.append(math.hypot(pose.x - reference.x, pose.y - reference.y))
    assert len(errors) > 100
    assert errors[0] < 0.2  # anchored where AMCL was
    assert 0.2 < max(errors) < localiser.position_std_m  # it drifts (no loop closure), within the drift model
