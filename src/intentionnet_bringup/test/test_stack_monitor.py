"""An intervention carries the localiser's error along instead of the localiser's odometry-reset guard eating it."""

from __future__ import annotations

import math

import pytest

from intentionnet_bringup.stack_monitor import belief_after_move
from intentionnet_common.geometry import Pose2D


def test_the_belief_moves_as_the_odometry_says_keeping_its_error():
    truth, landed = Pose2D(10.0, 20.0, 0.0), Pose2D(4.0, 26.0, -math.pi / 2)   # put back on the route, facing south
    estimate = Pose2D(11.0, 19.0, 0.3)                                         # 1.4 m and 0.3 rad off
    odom_frame = Pose2D(-50.0, 7.0, 1.1)                                       # odometry has its own frame
    odom_before, odom_after = odom_frame.compose(truth), odom_frame.compose(landed)
    belief = belief_after_move(estimate, odom_before, odom_after)
    error_before = estimate.compose(truth.inverse())   # the drift as odometry leaves it: a map-frame transform
    error_after = belief.compose(landed.inverse())
    assert (error_after.x, error_after.y, error_after.yaw) == pytest.approx(
        (error_before.x, error_before.y, error_before.yaw))


def test_a_perfect_belief_lands_where_the_robot_does():
    pose, landed = Pose2D(3.0, 4.0, 1.0), Pose2D(-2.0, 7.0, 2.5)
    belief = belief_after_move(pose, pose, landed)
    assert (belief.x, belief.y, belief.yaw) == pytest.approx((landed.x, landed.y, landed.yaw))
