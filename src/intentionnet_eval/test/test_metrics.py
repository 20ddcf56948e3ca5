import numpy as np
import pytest

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.intervention import InterventionMonitor, InterventionPolicy, ProgressWatch, reached
from intentionnet_eval.metrics import aggregate, mean_jerk, path_length, summarise_run


def test_path_length_of_a_right_angle():
    assert path_length(np.array([[0, 0], [3, 0], [3, 4]])) == pytest.approx(7.0)


def test_constant_and_linear_commands_have_no_jerk_but_a_step_does():
    t = np.linspace(0, 10, 101)
    assert mean_jerk(t, np.full_like(t, 0.5), 0.1 * t) == pytest.approx(0.0, abs=1e-9)
    step = np.where(t > 5, 1.0, 0.0)
    assert mean_jerk(t, step, np.zeros_like(t)) > 1.0


def test_quadratic_velocity_has_its_second_derivative_as_jerk():
    t = np.linspace(0, 4, 401)
    assert mean_jerk(t, 0.25 * t ** 2, np.zeros_like(t)) == pytest.approx(0.5, rel=1e-3)


def test_summary_and_aggregate():
    t = np.arange(0, 11.0)
    xy = np.stack([t * 10, np.zeros_like(t)], axis=1)
    run = summarise_run(True, 2, t, xy, np.ones_like(t), np.zeros_like(t), final_drift_m=3.0)
    assert run.path_length_m == pytest.approx(100.0)
    assert run.interventions_per_100m == pytest.approx(2.0)
    assert run.final_drift_m == pytest.approx(3.0)
    failed = summarise_run(False, 0, t, xy, np.ones_like(t), np.zeros_like(t))
    table = aggregate([run, failed])
    assert table['success_rate'] == 0.5
    assert table['mean_interventions'] == 1.0
    assert table['interventions_per_100m'] == pytest.approx(1.0)


def test_intervention_on_collision_resets_onto_the_path_facing_along_it():
    monitor = InterventionMonitor(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]))
    assert monitor.update(0.0, Pose2D(4.0, 0.5, 0.0), collided=False) is None
    reset = monitor.update(0.1, Pose2D(4.0, 1.0, 2.0), collided=True)
    assert monitor.count == 1
    assert (reset.x, reset.y, reset.yaw) == pytest.approx((4.5, 0.0, 0.0))
    reset = monitor.update(0.2, Pose2D(10.4, 5.0, 0.0), collided=True)
    assert (reset.x, reset.y, reset.yaw) == pytest.approx((10.0, 5.5, np.pi / 2))


def test_intervention_when_stuck_for_the_policy_time():
    monitor = InterventionMonitor(np.array([[0.0, 0.0], [10.0, 0.0]]), InterventionPolicy(stuck_time_s=5.0))
    for k in range(50):
        assert monitor.update(k * 0.1, Pose2D(2.0 + 0.001 * k, 0.0, 0.0), collided=False) is None
    assert monitor.update(5.0, Pose2D(2.05, 0.0, 0.0), collided=False) is not None
    moving = InterventionMonitor(np.array([[0.0, 0.0], [10.0, 0.0]]))
    assert all(moving.update(k * 0.1, Pose2D(0.1 * k, 0.0, 0.0), False) is None for k in range(80))
    turning_round = InterventionMonitor(np.array([[0.0, 0.0], [10.0, 0.0]]))   # on the spot, as told to
    assert all(turning_round.update(k * 0.1, Pose2D(2.0, 0.0, 0.09 * k), False) is None for k in range(80))
    wobbling = InterventionMonitor(np.array([[0.0, 0.0], [10.0, 0.0]]))       # a little to and fro is not
    assert any(wobbling.update(k * 0.1, Pose2D(2.0, 0.0, 0.3 * np.sin(k)), False) is not None for k in range(80))


def test_a_later_stretch_passing_close_by_does_not_capture_the_reset():
    # Out along y = 0, a loop, and back along y = 1: at x = 5 the return leg is only 1 m away.
    path = np.array([[0.0, 0.0], [40.0, 0.0], [40.0, 1.0], [0.0, 1.0]])
    monitor = InterventionMonitor(path)
    for k in range(20):
        monitor.update(0.1 * k, Pose2D(0.25 * k, 0.0, 0.0), collided=False)
    reset = monitor.update(2.0, Pose2D(5.0, 0.9, 0.0), collided=True)
    assert reset.y == pytest.approx(0.0) and reset.x == pytest.approx(5.5)


def test_an_operator_called_back_to_the_same_spot_carries_the_robot_further_past_it_each_time():
    monitor = InterventionMonitor(np.array([[0.0, 0.0], [50.0, 0.0]]))   # resume 0.5 m on, lost 5 m
    x, resumed = 10.0, []
    for k in range(6):                      # into the same wall just after every reset
        reset = monitor.update(float(k), Pose2D(x, 0.0, 0.0), collided=True)
        resumed.append(round(reset.x - x, 3))
        x = reset.x + 0.2
    assert resumed == [0.5, 1.0, 2.0, 4.0, 5.0, 5.0]
    far_on = monitor.update(7.0, Pose2D(x + 10.0, 0.0, 0.0), collided=True)   # a new spot: the rule's 0.5 m
    assert far_on.x == pytest.approx(x + 10.5) and monitor.last_resume_ahead_m == 0.5


def test_moving_without_getting_closer_is_lost_only_when_asked():
    assert not any(ProgressWatch(InterventionPolicy()).update(0.1 * k, 50.0) for k in range(600))
    watch = ProgressWatch(InterventionPolicy(lost_time_s=30.0, lost_progress_m=2.0))
    remaining = [50.0 - 0.05 * k if k < 100 else 45.0 + np.sin(k / 20.0) for k in range(600)]  # then it circles
    lost_at = next(k for k in range(600) if watch.update(0.1 * k, remaining[k]))
    assert 37.0 <= 0.1 * lost_at <= 40.0   # the last 2 m gained by ~8 s, progress stopped at 10 s: lost ~30 s on
    watch.restart()
    assert not watch.update(0.1 * (lost_at + 1), 45.0)


def test_a_lost_robot_is_led_further_along_the_path():
    policy = InterventionPolicy(lost_time_s=30.0, lost_resume_ahead_m=5.0)
    monitor = InterventionMonitor(np.array([[0.0, 0.0], [50.0, 0.0]]), policy)
    assert monitor.update(0.0, Pose2D(10.0, 3.0, 2.0), collided=False) is None
    reset = monitor.update(0.1, Pose2D(10.2, 3.0, 2.2), collided=False, lost=True)
    assert (reset.x, reset.y, reset.yaw) == pytest.approx((15.2, 0.0, 0.0))


def test_an_episode_section_and_its_overrides_set_the_intervention_rule():
    from intentionnet_eval.imitation.config import EPISODE_DEFAULTS
    from intentionnet_eval.imitation.episode import EpisodeSettings

    settings = EpisodeSettings.from_config({**EPISODE_DEFAULTS, 'lost_time_s': 12.0}, {}, {}, stuck_time_s=3.0)
    assert settings.intervention == InterventionPolicy(stuck_time_s=3.0, lost_time_s=12.0)
    assert (settings.intervention.resume_ahead(lost=True), settings.intervention.resume_ahead(lost=False)) == (5.0, 0.5)


def test_the_goal_is_reached_within_the_tolerance_and_in_sight_of_it():
    from intentionnet_planner.maplite import OccupancyMap

    free = np.ones((40, 40), dtype=bool)
    free[:, 20] = False  # a wall at x = 2.0-2.1 m
    grid = OccupancyMap(map_id='room', resolution=0.1, origin=(0.0, 0.0), free=free, unknown=np.zeros_like(free))
    goal = (1.5, 1.0)
    assert reached((0.2, 1.5), goal, 2.0) and reached((0.2, 1.5), goal, 2.0, grid)
    assert not reached((0.2, 1.5), goal, 1.0)
    assert reached((2.5, 1.0), goal, 2.0) and not reached((2.5, 1.0), goal, 2.0, grid)  # behind the wall
    assert InterventionPolicy.from_mapping({'goal_tolerance_m': 3.0}).goal_tolerance_m == 3.0
