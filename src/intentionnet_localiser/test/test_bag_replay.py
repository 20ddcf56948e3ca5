"""A real Nav2 run (TurtleBot, ../shared/data/bags/nav2_turtlebot.mcap) replayed through the localiser."""

from __future__ import annotations

import bisect
import math
from pathlib import Path

import pytest

from intentionnet_common.geometry import Pose2D
from intentionnet_localiser.bag_reader import read_fixes, read_poses
from intentionnet_localiser.localiser import ODOMETRY_MODE, Localiser
from intentionnet_localiser.replay import TrackPoint, replay, summarise, track_length

BAG = Path(__file__).resolve().parents[3].parent / 'shared' / 'data' / 'bags' / 'nav2_turtlebot.mcap'


@pytest.fixture(scope='module')
def replayed() -> tuple[list[tuple[float, Pose2D]], list[tuple[float, Pose2D]], list[TrackPoint], Localiser]:
    """Anchor at AMCL's pose when odometry starts, then feed every odometry message (the bag has no GPS)."""
    odometry, amcl = read_poses(BAG, '/odom'), read_poses(BAG, '/amcl_pose')
    assert read_fixes(BAG, '/gps/fix') == []
    localiser = Localiser()
    amcl_stamps = [stamp for stamp, _ in amcl]
    start = amcl[max(0, bisect.bisect_right(amcl_stamps, odometry[0][0]) - 1)][1]
    localiser.anchor('nav2_map', start, std_m=0.1)
    return odometry, amcl, replay(localiser, odometry), localiser


def test_the_track_is_as_long_as_the_odometry_itself(replayed):
    odometry, _, track, localiser = replayed
    own_length = track_length([pose for _, pose in odometry])
    assert own_length > 30.0  # the run drives about 34 m
    assert len(track) == len(odometry)
    assert track_length([point.pose for point in track]) == pytest.approx(own_length, rel=1e-9)
    assert summarise(track, localiser)['distance_by_mode_m'] == {'odometry': pytest.approx(own_length, rel=1e-9)}
    assert localiser.distance_since_anchor_m == pytest.approx(own_length, rel=1e-9)
    counters = localiser.counters
    assert (counters.odom_nan, counters.odom_out_of_order, counters.odom_resets) == (0, 0, 0)
    assert localiser.layer == 'nav2_map' and localiser.mode == ODOMETRY_MODE


def test_the_drift_against_amcl_stays_inside_the_reported_sigma(replayed):
    _, amcl, track, localiser = replayed
    stamps = [point.stamp for point in track]
    errors = []
    for stamp, reference in amcl:
        if stamp < stamps[0]:
            continue
        pose = track[min(bisect.bisect_left(stamps, stamp), len(track) - 1)].pose
        errors.append(math.hypot(pose.x - reference.x, pose.y - reference.y))
    assert len(errors) > 100
    assert errors[0] < 0.2  # anchored where AMCL was
    assert 0.2 < max(errors) < localiser.position_std_m  # it drifts (no loop closure), within the drift model
