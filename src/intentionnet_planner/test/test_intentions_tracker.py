"""The intention tracker: turns issued ahead, monotone windowed progress, Exit crossings, off-route detection,
turning round towards the route."""

import numpy as np
import pytest
from corridor_maps import corridor_map, route_on_map

from intentionnet_common.config import ConfigError
from intentionnet_planner.intentions.tracker import IntentionTracker
from intentionnet_planner.search.config import PlannerConfig, load_params_files
from intentionnet_planner.search.route import RouteSegment, assemble_route

L_CORRIDOR = [(0, 0, 20, 2), (18, 0, 20, 20)]
U_TURN = [(0, 0, 20, 2), (18, 0, 20, 5), (0, 3, 20, 5)]  # the way back runs 3 m beside the way out


def walk(points: np.ndarray, step: float = 0.2) -> np.ndarray:
    """Poses every `step` metres along a polyline."""
    lengths = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])
    s = np.arange(0.0, lengths[-1] + 1e-9, step)
    return np.stack([np.interp(s, lengths, points[:, 0]), np.interp(s, lengths, points[:, 1])], axis=1)


def test_an_l_route_says_forward_left_forward_stop_and_turns_well_ahead():
    config = PlannerConfig(turn_lookahead_m=2.0)
    route = route_on_map(corridor_map(L_CORRIDOR), (1, 1), (19, 19), config)
    tracker = IntentionTracker(route, config)
    turn = route.intentions[0]
    said = []
    for x, y in walk(np.array([[1, 1], [19, 1], [19, 19]], float)):
        state = tracker.update('corridors', x, y)
        said.append((state.word, state.progress_m))
    spoken = [word for i, (word, _) in enumerate(said) if i == 0 or said[i - 1][0] != word]
    assert spoken == ['forward', 'left', 'forward', 'stop']
    first_left = next(s for word, s in said if word == 'left')
    assert first_left == pytest.approx(turn.s - turn.radius - 2.0, abs=0.3)
    progress = [s for _, s in said]
    assert progress == sorted(progress) and said[-1][1] == pytest.approx(route.length_m, abs=0.3)


def test_progress_never_goes_back_and_the_parallel_corridor_cannot_capture_it():
    config = PlannerConfig()
    route = route_on_map(corridor_map(U_TURN), (1, 1), (1, 4), config)
    tracker = IntentionTracker(route, config)
    for x in np.arange(1.0, 6.0, 0.25):
        tracker.update('corridors', x, 1.0)
    before = tracker.progress_m
    state = tracker.update('corridors', 5.0, 4.0)  # on the way back, 3 m across, ~30 m further on the route
    assert state.progress_m == pytest.approx(before, abs=1e-9)
    assert state.distance_left_m > 20.0
    state = tracker.update('corridors', 2.0, 1.0)  # a step back
    assert state.progress_m == pytest.approx(before)


def test_off_route_after_enough_poses_away_and_back_on_route_clears_it():
    config = PlannerConfig(off_route_distance_m=3.0, off_route_updates=3)
    route = route_on_map(corridor_map(L_CORRIDOR), (1, 1), (19, 19), config)
    tracker = IntentionTracker(route, config)
    tracker.update('corridors', 3.0, 1.0)
    flags = [tracker.update('corridors', 4.0, 6.0).off_route for _ in range(3)]
    assert flags == [False, False, True]
    assert not tracker.update('corridors', 4.0, 1.2).off_route
    assert [tracker.update('other_map', 4.0, 1.2).off_route for _ in range(3)][-1]


def test_a_robot_facing_away_from_the_route_is_told_to_turn_round_towards_it_until_it_faces_it():
    config = PlannerConfig(turn_round_deg=100.0, turn_round_done_deg=45.0)
    route = route_on_map(corridor_map(L_CORRIDOR), (1, 1), (19, 19), config)
    tracker = IntentionTracker(route, config)
    assert tracker.update('corridors', 3.0, 1.0, 0.0).word == 'forward'
    assert tracker.update('corridors', 3.0, 1.0).word == 'forward'           # heading unknown: never turns round
    said = [tracker.update('corridors', 3.0, 1.0, np.radians(yaw)) for yaw in (170, 120, 60, 40, 30)]
    assert [(s.word, s.turning_round) for s in said] == [('right', True)] * 3 + [('forward', False)] * 2
    said = [tracker.update('corridors', 3.0, 1.0, np.radians(yaw)).word for yaw in (-150, 170, 160)]
    assert said == ['left'] * 3       # the side chosen holds when the route passes right behind the robot
    tracker = IntentionTracker(route, config)
    for x, y in walk(np.array([[1, 1], [19, 1], [19, 19]], float)):
        tracker.update('corridors', x, y, np.pi / 2)
    assert tracker.update('corridors', 19.0, 19.0, -np.pi / 2).word == 'stop'   # at the goal stop is never replaced
    never = PlannerConfig(turn_round_deg=180.0)
    assert IntentionTracker(route, never).update('corridors', 3.0, 1.0, np.pi - 0.01).word == 'forward'
    with pytest.raises(ValueError, match='turn_round_done_deg'):
        PlannerConfig.from_mapping({'turn_round_done_deg': 120.0})


def two_floor_route(config: PlannerConfig):
    """East 10 m on floor 1 to the stairs, north 10 m on floor 2 from its stairs."""
    segments = [RouteSegment('f1', 'intra', np.array([[0, 0], [10, 0]], float), None, 'f1_stairs'),
                RouteSegment('f2', 'inter_map', np.array([[50, 50]], float), 'f1_stairs', 'f2_stairs'),
                RouteSegment('f2', 'intra', np.array([[50, 50], [50, 60]], float), 'f2_stairs', None)]
    return assemble_route(segments, config)


def test_passing_an_exit_switches_layer_once_and_old_layer_poses_are_held():
    config = PlannerConfig(exit_reach_m=1.0)
    route = two_floor_route(config)
    assert route.layers == ['f1', 'f2'] and route.exits == ['f1_stairs', 'f2_stairs']
    tracker = IntentionTracker(route, config)
    xs = np.arange(0.0, 9.6, 0.5)
    crossings = [tracker.update('f1', x, 0.0).crossed_exit for x in xs]
    assert crossings.count('f2_stairs') == 1 and xs[crossings.index('f2_stairs')] == 9.0  # exit_reach_m before
    state = tracker.update('f1', 9.8, 0.1)  # the localiser has not re-anchored yet
    assert state.layer == 'f2' and not state.off_route and state.crossed_exit is None
    assert tracker.exit_heading() == pytest.approx(np.pi / 2)
    state = tracker.update('f2', 50.0, 55.0)
    assert state.progress_m == pytest.approx(15.0) and state.segment_index == 2


def test_a_localiser_that_switches_layer_first_moves_the_tracker_on():
    config = PlannerConfig()
    tracker = IntentionTracker(two_floor_route(config), config)
    tracker.update('f1', 5.0, 0.0)
    state = tracker.update('f2', 50.0, 51.0)
    assert state.layer == 'f2' and state.crossed_exit == 'f2_stairs' and state.progress_m == pytest.approx(11.0)


def test_the_intention_rule_holds_the_settings_that_time_the_words():
    rule = PlannerConfig().intention_rule()
    assert rule['max_influence_radius_m'] == 5.0 and rule['turn_lookahead_m'] == 2.0
    assert 'off_route_updates' not in rule and 'snap_distance_m' not in rule   # they do not change the words
    assert PlannerConfig().intention_rule_differences(rule) == []
    assert PlannerConfig(turn_lookahead_m=3.0).intention_rule_differences(rule) == ['turn_lookahead_m: 2.0 -> 3.0']


def test_the_rule_a_stack_runs_merges_its_parameter_files_as_ros_does(tmp_path):
    base, site = tmp_path / 'planner.yaml', tmp_path / 'site_planner.yaml'
    base.write_text('/**:\n  ros__parameters:\n    turn_lookahead_m: 3.0\n    goal_radius_m: 2.0\n    site: a\n')
    site.write_text('/**:\n  ros__parameters:\n    goal_radius_m: 1.5\n')
    config = load_params_files([str(base), str(site)], {'rdp_tolerance_m': 0.5})
    assert (config.turn_lookahead_m, config.goal_radius_m, config.rdp_tolerance_m) == (3.0, 1.5, 0.5)
    assert load_params_files([]) == PlannerConfig()
    site.write_text('planner: [1, 2]\n')
    with pytest.raises(ConfigError, match=r'site_planner\.yaml: expected'):
        load_params_files([str(base), str(site)])


def test_a_robot_carried_back_into_a_dead_end_it_skipped_is_told_the_way_from_there_not_stop():
    # In along y = 1 to x = 15, back out along the same line to x = 2: the two passes lie on each other.
    config = PlannerConfig()
    route = assemble_route([RouteSegment('corridors', 'intra', np.array([[1.0, 1.0], [15.0, 1.0], [2.0, 1.0]]))],
                           config)
    tracker = IntentionTracker(route, config)
    for x in np.arange(1.0, 3.0, 0.2):
        tracker.update('corridors', x, 1.0, 0.0)
    tracker.s_leg = route.length_m   # believed finished, as after skipping the dead end (the window was jumped)
    assert tracker.update('corridors', 2.0, 1.0, np.pi).word == 'stop'
    tracker.relocate(6.0, 1.0, 0.0)  # put back on the way in, facing in
    state = tracker.update('corridors', 6.0, 1.0, 0.0)
    assert state.progress_m == pytest.approx(5.0, abs=0.2) and state.word != 'stop'
    tracker.relocate(6.0, 1.0, np.pi)  # the same spot facing out: the way back
    state = tracker.update('corridors', 6.0, 1.0, np.pi)
    assert state.progress_m == pytest.approx(14.0 + 9.0, abs=0.2) and state.word == 'forward'
    assert not state.turning_round and not state.off_route
