"""The intervention carries the localiser's error along instead of the localiser's odometry-reset guard eating it."""

from __future__ import annotations

import math

import pytest

from intentionnet_bringup.stack_monitor import Carried
from intentionnet_common.geometry import Pose2D


def test_the_belief_moves_as_the_robot_was_moved_keeping_its_error():
    truth = Pose2D(10.0, 20.0, 0.0)
    estimate = Pose2D(11.0, 19.0, 0.3)            # 1.4 m and 0.3 rad off
    landed = Pose2D(4.0, 26.0, -math.pi / 2)       # put back on the route, facing south
    belief = Carried('lib_l1', truth, estimate, 2.0).estimate_after(landed)
    assert belief.yaw == pytest.approx(-math.pi / 2 + 0.3)
    error_before = estimate.compose(truth.inverse())   # the drift as odometry leaves it: a map-frame transform
    error_after = belief.compose(landed.inverse())
    assert (error_after.x, error_after.y, error_after.yaw) == pytest.approx(
        (error_before.x, error_before.y, error_before.yaw))


def test_a_perfect_belief_lands_where_the_robot_does():
    pose = Pose2D(3.0, 4.0, 1.0)
    landed = Pose2D(-2.0, 7.0, 2.5)
    belief = Carried('utm', pose, pose, 0.0).estimate_after(landed)
    assert (belief.x, belief.y, belief.yaw) == pytest.approx((landed.x, landed.y, landed.yaw))
