"""Interventions: the localiser's error is carried along (not eaten by its odometry-reset guard), and a robot stuck
at a door is taken through it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from intentionnet_bringup.stack_monitor import belief_after_move, through_exit
from intentionnet_common.geometry import Pose2D
from intentionnet_eval.intervention import InterventionPolicy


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


PLAN = [('lib_l1', np.array([[40.0, 2.0], [35.25, 1.0]])),
        ('utm', np.array([[443921.0, 4656216.4], [443921.0, 4656187.0]]))]


def test_stuck_at_a_door_the_operator_takes_the_robot_through_it():
    layer, pose = through_exit(PLAN, 'lib_l1', PLAN[0][1][-1], Pose2D(35.5, 1.2, math.pi), InterventionPolicy())
    assert layer == 'utm' and (pose.x, pose.y) == pytest.approx((443921.0, 4656215.9))
    assert pose.yaw == pytest.approx(-math.pi / 2)


def test_a_door_the_planner_believes_passed_still_leads_onto_the_plan():
    outdoors = PLAN[1:]
    layer, _ = through_exit(outdoors, 'lib_l1', PLAN[0][1][-1], Pose2D(35.5, 1.2, math.pi), InterventionPolicy())
    assert layer == 'utm'


def test_elsewhere_on_the_path_the_robot_stays_on_its_layer():
    reset = Pose2D(39.0, 1.8, math.pi)
    assert through_exit(PLAN, 'lib_l1', PLAN[0][1][-1], reset, InterventionPolicy()) == ('lib_l1', reset)
    assert through_exit(PLAN, 'utm', PLAN[1][1][-1], Pose2D(443921.0, 4656187.5, 0.0),
                        InterventionPolicy())[0] == 'utm'   # the goal's layer: nowhere further to go
