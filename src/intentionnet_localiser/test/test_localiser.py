"""The localiser's logic on synthetic walks: drift, GPS correction, outages, multipath, transitions."""

from __future__ import annotations

import json
import math

import pytest
from walk import Walk, utm

from intentionnet_common.geometry import Pose2D, wrap_angle
from intentionnet_localiser.gps import GOOD, INCONSISTENT, JUMP, NO_FIX, POOR_COVARIANCE, DeniedZone, GpsFix
from intentionnet_localiser.localiser import (
    GPS_MODE,
    ODOMETRY_MODE,
    ExitCrossing,
    Localiser,
    LocaliserConfig,
    parse_exit_crossed,
)


def close(a: Pose2D, b: Pose2D, tolerance: float = 1e-9) -> bool:
    """Poses equal up to rounding, headings compared across the wrap."""
    return math.hypot(a.x - b.x, a.y - b.y) < tolerance and abs(wrap_angle(a.yaw - b.yaw)) < tolerance


def outdoor_walk(**walk_args) -> Walk:
    """A localiser anchored outdoors at the truth, already in GPS mode after a few seconds of walking."""
    localiser = Localiser(LocaliserConfig())
    walk = Walk(localiser, Pose2D(0.0, 0.0, 0.3), **walk_args)
    walk.step(0.0, 0.0)
    localiser.anchor('utm', Pose2D(*utm(0.0, 0.0), 0.3), std_m=1.0)
    walk.walk(8.0)
    assert localiser.mode == GPS_MODE
    return walk


def test_odometry_with_a_known_yaw_drift_gives_the_drifted_arc():
    localiser = Localiser()
    walk = Walk(localiser, Pose2D(0.0, 0.0, 0.0), yaw_bias=0.02, odom_frame_yaw=1.1)
    walk.step(0.0, 0.0)
    anchor = Pose2D(2.0, 3.0, 0.5)
    localiser.anchor('lab_l1', anchor, std_m=0.5)
    walk.walk(20.0, v=1.0, gps=False)
    # A straight walk seen by odometry as a regular polygon: n chords of v dt, each turned by alpha.
    n, chord, alpha = 400, 1.0 * walk.dt, 0.02 * walk.dt
    length = chord * math.sin(n * alpha / 2) / math.sin(alpha / 2)
    bend = (n - 1) * alpha / 2
    expected = anchor.compose(Pose2D(length * math.cos(bend), length * math.sin(bend), n * alpha))
    pose = localiser.pose
    assert (pose.x, pose.y) == pytest.approx((expected.x, expected.y), abs=1e-6)
    assert pose.yaw == pytest.approx(expected.yaw, abs=1e-9)
    assert localiser.distance_since_anchor_m == pytest.approx(20.0, rel=1e-6)
    assert localiser.layer == 'lab_l1' and localiser.mode == ODOMETRY_MODE


def test_odometry_with_a_scale_drift_overshoots_by_that_scale():
    localiser = Localiser()
    walk = Walk(localiser, Pose2D(0.0, 0.0, 0.0), scale=1.05)
    walk.step(0.0, 0.0)
    localiser.anchor('lab_l1', Pose2D(0.0, 0.0, 0.0), std_m=0.5)
    walk.walk(10.0, v=1.0, gps=False)
    assert localiser.pose.x == pytest.approx(10.5, abs=1e-6)
    assert localiser.position_std_m == pytest.approx(0.5 + 0.05 * 10.5, abs=1e-6)


def test_gps_holds_the_pose_on_the_truth_while_odometry_drifts():
    walk = outdoor_walk(yaw_bias=0.03, scale=1.08, seed=1)
    walk.walk(90.0, v=1.2, w=0.05)
    odometry_only = Walk(Localiser(), Pose2D(0.0, 0.0, 0.3), yaw_bias=0.03, scale=1.08)
    odometry_only.step(0.0, 0.0)
    odometry_only.localiser.anchor('utm', Pose2D(*utm(0.0, 0.0), 0.3), std_m=1.0)
    odometry_only.walk(98.0, v=1.2, w=0.05, gps=False)
    assert odometry_only.error() > 20.0
    assert walk.error() < 2.0
    assert walk.localiser.counters.gps_accepted > 80


def test_heading_offset_is_learnt_from_the_gps_track():
    localiser = Localiser()
    walk = Walk(localiser, Pose2D(0.0, 0.0, 0.8), odom_frame_yaw=0.6)
    walk.step(0.0, 0.0)
    localiser.anchor('utm', Pose2D(*utm(0.0, 0.0), 0.8 - 0.3), std_m=1.0)  # heading wrong by 0.3 rad
    walk.walk(70.0, v=1.3)
    assert localiser.heading.samples >= 8
    assert abs(wrap_angle(localiser.pose.yaw - walk.truth.yaw)) < 0.05
    assert localiser.heading_offset == pytest.approx(0.6, abs=0.05)


def test_an_unknown_initial_place_outdoors_is_set_by_the_first_good_fixes():
    localiser = Localiser()
    walk = Walk(localiser, Pose2D(0.0, 0.0, 0.0), seed=6)
    walk.step(0.0, 0.0)
    localiser.anchor('utm', Pose2D(*utm(-3000.0, 800.0), 0.0), std_m=math.inf)  # a guess kilometres off
    grades = []
    while len(grades) < localiser.config.gps_enter_count - 1:
        grades += walk.walk(0.5)
    assert localiser.mode == ODOMETRY_MODE and walk.error() > 1000.0
    while len(grades) < localiser.config.gps_enter_count:
        grades += walk.walk(0.5)
    assert grades == [GOOD] * localiser.config.gps_enter_count
    assert localiser.mode == GPS_MODE and walk.error() < 2.0
    assert localiser.position_std_m == pytest.approx(walk.gps_std)


def test_a_multipath_jump_is_rejected_and_moves_nothing():
    walk = outdoor_walk(seed=2)
    walk.walk(5.0)
    walk.step(1.2, 0.0)
    before = walk.localiser.pose
    assert walk.fix(offset=(18.0, -9.0)) == JUMP
    after = walk.localiser.pose
    assert math.hypot(after.x - before.x, after.y - before.y) == 0.0
    assert walk.localiser.mode == GPS_MODE
    assert walk.walk(5.0) == [GOOD] * 5
    assert walk.error() < 1.5


def test_sustained_multipath_is_refused_while_odometry_holds_the_pose():
    walk = outdoor_walk(seed=7)
    walk.walk(5.0)
    grades = []
    for _ in range(8):  # 8 s of fixes 15 m off, steady enough to pass the fix-to-fix speed test after a while
        walk.walk(1.0, gps=False)
        grades.append(walk.fix(offset=(0.0, 15.0)))
    assert set(grades) <= {JUMP, INCONSISTENT} and INCONSISTENT in grades
    assert walk.localiser.mode == ODOMETRY_MODE
    assert walk.error() < 1.5
    assert set(walk.walk(8.0)) == {GOOD} and walk.localiser.mode == GPS_MODE


def test_no_fix_messages_count_as_bad_fixes_even_with_nan_coordinates():
    walk = outdoor_walk(seed=8)
    for _ in range(walk.localiser.config.gps_exit_count):
        walk.walk(0.5, gps=False)
        assert walk.localiser.update_gps(GpsFix(walk.time, math.nan, math.nan, -1, math.inf)) == NO_FIX
    assert walk.localiser.mode == ODOMETRY_MODE and walk.localiser.counters.gps_nan == 0


def test_a_gps_outage_falls_back_to_odometry_and_gps_resumes_after_the_enter_count():
    walk = outdoor_walk(yaw_bias=0.003, seed=3)
    walk.walk(10.0, gps=False)  # receiver silent: no fixes at all
    assert walk.localiser.mode == ODOMETRY_MODE
    walk.walk(20.0, gps=False)
    drifted = walk.error()
    assert drifted > 1.5
    grades = walk.walk(walk.localiser.config.gps_enter_count + 0.5)
    assert walk.localiser.mode == GPS_MODE and set(grades) == {GOOD}
    walk.walk(3.0)
    assert walk.error() < drifted / 2


def test_after_heavy_drift_consistent_fixes_overrule_the_pose_in_capped_steps():
    walk = outdoor_walk(yaw_bias=0.015, seed=3)
    walk.walk(30.0, gps=False)
    drifted = walk.error()
    assert drifted > 10.0  # far beyond the drift model: the first fixes look inconsistent
    config = walk.localiser.config
    grades = walk.walk(config.gps_reconcile_count + 0.5)
    assert grades[:-1] == [INCONSISTENT] * (config.gps_reconcile_count - 1) and grades[-1] == GOOD
    assert walk.localiser.mode == GPS_MODE
    walk.walk(8.0)
    assert walk.error() < 2.0
    # The pose slides onto GPS in capped steps instead of jumping the whole error at once.
    assert walk.largest_step() <= config.max_correction_m + 1.2 * walk.dt + 1e-9


def test_degraded_fixes_switch_to_odometry_after_the_exit_count():
    walk = outdoor_walk(seed=4)
    config = walk.localiser.config
    for count in range(1, config.gps_exit_count + 1):
        walk.walk(1.0, gps=False)
        assert walk.fix(std=8.0) == POOR_COVARIANCE
        assert walk.localiser.mode == (ODOMETRY_MODE if count == config.gps_exit_count else GPS_MODE)
    grades = walk.walk(config.gps_enter_count - 1)
    assert grades == [GOOD] * (config.gps_enter_count - 1) and walk.localiser.mode == ODOMETRY_MODE
    walk.walk(1.0)
    assert walk.localiser.mode == GPS_MODE


def test_going_indoors_re_anchors_and_ignores_gps_then_outdoors_returns_to_gps():
    walk = outdoor_walk(seed=5)
    localiser = walk.localiser
    localiser.cross_exit(ExitCrossing('lab_entrance', 'lab_l1', 30.0, 1.5, math.pi))
    assert localiser.layer == 'lab_l1' and localiser.mode == ODOMETRY_MODE
    assert close(localiser.pose, Pose2D(30.0, 1.5, math.pi))
    assert localiser.distance_since_anchor_m == 0.0
    walk.walk(10.0, v=1.0)  # good fixes keep coming through the windows: ignored indoors
    assert localiser.mode == ODOMETRY_MODE
    assert (localiser.pose.x, localiser.pose.y) == pytest.approx((20.0, 1.5), abs=1e-6)
    assert localiser.distance_since_anchor_m == pytest.approx(10.0)
    east, north = utm(walk.truth.x, walk.truth.y)  # out again where the walk really is
    localiser.cross_exit(parse_exit_crossed(
        f'{{"exit": "lab_entrance", "layer": "utm", "x": {east}, "y": {north}, "yaw": {walk.truth.yaw}}}'))
    assert localiser.layer == 'utm' and localiser.mode == ODOMETRY_MODE
    walk.walk(float(localiser.config.gps_enter_count))
    assert localiser.mode == GPS_MODE
    assert localiser.counters.anchors == 3
    assert walk.error() < 1.5


def test_an_exit_without_a_yaw_keeps_the_heading():
    localiser = Localiser()
    localiser.update_odometry(1.0, Pose2D(0.0, 0.0, 0.4))
    localiser.anchor('lab_l1', Pose2D(5.0, 5.0, 2.0), std_m=0.5)
    localiser.cross_exit(parse_exit_crossed('{"exit": "stairs", "layer": "lab_l2", "x": 1, "y": 2, "yaw": null}'))
    assert close(localiser.pose, Pose2D(1.0, 2.0, 2.0)) and localiser.layer == 'lab_l2'


def test_a_late_exit_message_carries_the_motion_since_the_planner_called_it():
    localiser = Localiser()
    localiser.update_odometry(1.0, Pose2D(0.0, 0.0, 0.0))
    localiser.anchor('lab_l1', Pose2D(68.0, 19.5, 0.5), std_m=0.5)
    seen = localiser.pose                                    # the planner calls the crossing here ...
    localiser.update_odometry(1.1, Pose2D(0.1, 0.0, -0.3))   # ... and the robot turns before it arrives
    message = json.dumps({'exit': 'lib_linkway', 'layer': 'lib_l1', 'x': 0.3, 'y': 19.5, 'yaw': seen.yaw,
                          'from': {'layer': 'lab_l1', 'x': seen.x, 'y': seen.y, 'yaw': seen.yaw}})
    localiser.cross_exit(parse_exit_crossed(message))
    expected = Pose2D(0.3, 19.5, 0.5).compose(Pose2D(0.1, 0.0, -0.3))
    assert localiser.layer == 'lib_l1' and close(localiser.pose, expected)
    localiser.update_odometry(1.2, Pose2D(1.1, 0.0, -0.3))
    assert localiser.pose.yaw == pytest.approx(0.2)          # the heading, not the stale one of the message


def test_an_exit_message_from_another_layer_is_taken_as_it_stands():
    localiser = Localiser()
    localiser.update_odometry(1.0, Pose2D(0.0, 0.0, 0.0))
    localiser.anchor('lab_l2', Pose2D(5.0, 19.5, 1.0), std_m=0.5)
    localiser.cross_exit(parse_exit_crossed('{"exit": "s", "layer": "lab_l1", "x": 5, "y": 19.5, "yaw": 1.0, '
                                            '"from": {"layer": "utm", "x": 0, "y": 0, "yaw": 0}}'))
    assert close(localiser.pose, Pose2D(5.0, 19.5, 1.0))


def stamped_walk() -> Localiser:
    """Odometry at 10 Hz walking east at 1 m/s from (0, 0), anchored at the start."""
    localiser = Localiser()
    localiser.update_odometry(1.0, Pose2D(0.0, 0.0, 0.0))
    localiser.anchor('lab_l1', Pose2D(0.0, 0.0, 0.0), std_m=0.5)
    for k in range(1, 11):
        localiser.update_odometry(1.0 + 0.1 * k, Pose2D(0.1 * k, 0.0, 0.0))
    return localiser


def test_a_stamped_anchor_carries_the_motion_since_its_stamp():
    localiser = stamped_walk()
    localiser.anchor('lab_l1', Pose2D(10.0, 5.0, math.pi / 2), std_m=0.5, stamp=1.5)  # at odometry x = 0.5
    assert close(localiser.pose, Pose2D(10.0, 5.5, math.pi / 2))


def test_an_anchor_stamped_ahead_waits_for_its_odometry_even_across_a_jump():
    localiser = stamped_walk()
    localiser.anchor('lab_l1', Pose2D(20.0, 0.0, 0.0), std_m=0.5, stamp=2.1)
    assert localiser.pose.x == pytest.approx(1.0)            # not yet
    localiser.update_odometry(2.1, Pose2D(14.0, 0.0, 0.0))   # a teleport the odometry saw: taken as a reset ...
    assert close(localiser.pose, Pose2D(20.0, 0.0, 0.0))     # ... and the anchor of that moment wins
    localiser.update_odometry(2.2, Pose2D(14.1, 0.0, 0.0))
    assert localiser.pose.x == pytest.approx(20.1)


def test_an_anchor_stamped_by_another_clock_holds_now():
    localiser = stamped_walk()
    localiser.anchor('lab_l1', Pose2D(3.0, 3.0, 0.0), std_m=0.5, stamp=1.7e9)  # wall time against sim time
    assert close(localiser.pose, Pose2D(3.0, 3.0, 0.0))


def test_gps_is_not_used_inside_a_denied_zone_beside_a_building():
    zone = DeniedZone(*utm(15.0, 0.0), 10.0)
    localiser = Localiser(LocaliserConfig(denied_zones=(zone,)))
    walk = Walk(localiser, Pose2D(0.0, 0.0, 0.0))
    walk.step(0.0, 0.0)
    localiser.anchor('utm', Pose2D(*utm(0.0, 0.0), 0.0), std_m=1.0)
    modes = []
    for _ in range(30):
        walk.walk(1.0, v=1.0)
        modes.append((round(walk.truth.x), localiser.mode))
    inside = [mode for x, mode in modes if 6 <= x <= 24]
    assert inside and set(inside) == {ODOMETRY_MODE}
    assert modes[4][1] == GPS_MODE and modes[-1][1] == GPS_MODE


def test_nan_and_out_of_order_messages_are_dropped_and_counted():
    localiser = Localiser()
    assert localiser.update_odometry(1.0, Pose2D(0.0, 0.0, 0.0))
    localiser.anchor('lab_l1', Pose2D(5.0, 5.0, 0.0), std_m=0.5)
    assert not localiser.update_odometry(2.0, Pose2D(math.nan, 0.0, 0.0))
    assert not localiser.update_odometry(0.5, Pose2D(0.1, 0.0, 0.0))
    assert not localiser.update_odometry(1.0, Pose2D(0.1, 0.0, 0.0))
    assert localiser.update_gps(GpsFix(3.0, math.nan, -87.6, 0, 1.0)) is None
    assert localiser.update_gps(GpsFix(3.0, 42.05, -87.67, 0, 1.0)) is not None
    assert localiser.update_gps(GpsFix(2.0, 42.05, -87.67, 0, 1.0)) is None
    counters = localiser.counters
    assert (counters.odom_nan, counters.odom_out_of_order, counters.gps_nan, counters.gps_out_of_order) == (1, 2, 1, 1)
    assert localiser.pose == Pose2D(5.0, 5.0, 0.0)


def test_an_odometry_reset_keeps_the_pose_where_it_was():
    localiser = Localiser()
    localiser.update_odometry(1.0, Pose2D(40.0, -3.0, 1.0))
    localiser.anchor('lab_l1', Pose2D(5.0, 5.0, 0.0), std_m=0.5)
    localiser.update_odometry(1.1, Pose2D(40.1, -3.0, 1.0))
    before = localiser.pose
    localiser.update_odometry(1.2, Pose2D(0.0, 0.0, 0.0))  # the VIO restarted at its origin
    assert close(localiser.pose, before)
    localiser.update_odometry(1.3, Pose2D(0.1, 0.0, 0.0))
    assert close(localiser.pose.compose(Pose2D(-0.1, 0.0, 0.0)), before)
    assert localiser.counters.odom_resets == 1


def test_an_anchor_before_any_odometry_waits_for_it():
    localiser = Localiser()
    localiser.anchor('lab_l1', Pose2D(1.0, 2.0, 0.5), std_m=0.5)
    assert localiser.pose is None
    localiser.update_odometry(1.0, Pose2D(7.0, 7.0, -2.0))
    assert close(localiser.pose, Pose2D(1.0, 2.0, 0.5))


def test_an_exit_message_as_the_planner_writes_it_is_read():
    crossing = parse_exit_crossed('{"exit": null, "layer": "lab_l2", "x": 12.5, "y": 3.0, "yaw": -1.5708}')
    assert crossing == ExitCrossing(None, 'lab_l2', 12.5, 3.0, -1.5708)


@pytest.mark.parametrize(('text', 'problem'), [
    ('not json', 'not JSON'),
    ('[1, 2]', 'JSON object'),
    ('{"exit": "a", "layer": "utm", "x": 1}', 'missing y'),
    ('{"exit": "a", "layer": "", "x": 1, "y": 2}', 'non-empty'),
    ('{"exit": "a", "layer": "utm", "x": "east", "y": 2}', 'numbers'),
    ('{"exit": "a", "layer": "utm", "x": NaN, "y": 2}', 'finite'),
    ('{"exit": "a", "layer": "utm", "x": 1, "y": 2, "from": {"x": 1, "y": 2, "yaw": 0}}', 'non-empty "layer"'),
    ('{"exit": "a", "layer": "utm", "x": 1, "y": 2, "from": {"layer": "m", "x": 1, "y": 2}}', 'needs numbers'),
])
def test_bad_exit_messages_are_refused_with_the_reason(text, problem):
    with pytest.raises(ValueError, match=problem):
        parse_exit_crossed(text)
