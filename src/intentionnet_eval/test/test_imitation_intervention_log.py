"""Every intervention of an episode is logged with its cause and what the robot was told and doing."""

from __future__ import annotations

import itertools
import math

import pytest

from intentionnet_eval.imitation import runner
from intentionnet_eval.imitation.config import load_imitation_config
from intentionnet_eval.imitation.evaluate_command import aggregate
from intentionnet_eval.imitation.runner import Job, run_job
from intentionnet_eval.imitation.worlds import parse_world_spec


class StraightAhead:
    """A 'policy' that ignores the cameras and walks straight: it must hit the first wall at a turn."""

    intention_kind = 'dlm'

    def reset(self) -> None:
        """No state to clear."""

    def step(self, images, word: str) -> tuple[float, float]:
        """Full speed ahead, whatever the word."""
        return 0.8, 0.0


class Circling(StraightAhead):
    """Walks small circles: it keeps moving (never stuck) but gets no closer to the goal."""

    def step(self, images, word: str) -> tuple[float, float]:
        """Slow and turning."""
        return 0.3, 0.8


def short_route_on(world_spec: str, driver: str, patches: tuple[tuple[object, str, object], ...],
                   settings: dict[str, dict] | None = None) -> dict:
    """One short route of the world (small images, no DART noise), with (target, name, value) patched meanwhile
    and config sections updated with `settings`."""
    config = load_imitation_config(None)
    config['sim'] = {'image_width': 16, 'image_height': 16}
    for section, values in (settings or {}).items():
        config[section].update(values)
    config['routes']['eval'] = {'min_length_m': 20.0, 'max_length_m': 40.0, 'min_turns': 1}
    patch = pytest.MonkeyPatch()
    for target, name, value in patches:
        patch.setattr(target, name, value)
    try:
        return run_job(Job(index=0, source=parse_world_spec(world_spec)[0], route_kind='eval', seed=2,
                           config=config, driver=driver, dart_scale=0.0))
    finally:
        patch.undo()


def straight_ahead_on(world_spec: str) -> dict:
    """One short route of the world driven by StraightAhead."""
    return short_route_on(world_spec, 'policy', ((runner, '_policy', lambda job: StraightAhead()),))


@pytest.fixture(scope='module')
def result() -> dict:
    """A corridor route: StraightAhead hits the walls."""
    return straight_ahead_on('corridors:1@3')


def test_on_open_ground_straying_off_the_path_is_the_intervention():
    park = straight_ahead_on('parks:1@40005')
    causes = {e['cause'] for e in park['interventions_log']}
    assert park['interventions'] > 0 and 'off_path' in causes
    assert all(e['off_route_m'] > 2.0 for e in park['interventions_log'] if e['cause'] == 'off_path')


def test_moving_without_getting_closer_is_the_lost_intervention():
    circles = short_route_on('halls:1@3', 'policy', ((runner, '_policy', lambda job: Circling()),))
    lost = [e for e in circles['interventions_log'] if e['cause'] == 'lost']
    assert lost and not circles['success']
    times = [0.0] + [e['t'] for e in lost]
    assert all(later - earlier >= 30.0 for earlier, later in itertools.pairwise(times))  # lost_time_s apart


def test_each_intervention_has_an_entry_saying_why(result):
    events = result['interventions_log']
    assert result['interventions'] > 0 and len(events) == result['interventions']
    assert {e['cause'] for e in events} <= {'wall', 'stuck'} | {e['cause'] for e in events if '_' in e['cause']}
    assert all(e['word'] in ('forward', 'left', 'right', 'stop') for e in events)
    assert all(e['word'] in ('left', 'right') for e in events if e['turning_round'])   # told to face the route
    assert all(e['linear_mps'] == 0.8 and e['angular_radps'] == 0.0 for e in events)
    progress = [e['route_s_m'] for e in events]
    assert progress == sorted(progress) and all(e['route_clearance_m'] > 0.0 for e in events)


def test_each_intervention_keeps_its_approach_for_a_close_up(result):
    from intentionnet_eval.imitation.episode import APPROACH_S, APPROACH_STEP

    for event in result['interventions_log']:
        approach = event['approach']
        assert 1 <= len(approach) <= APPROACH_S / 0.1 / APPROACH_STEP + 1
        last_x, last_y, last_yaw = approach[-1]   # the last kept pose is where it was stopped
        assert (last_x, last_y, last_yaw) == pytest.approx((event['x'], event['y'], event['yaw']), abs=0.01)
        steps = [math.dist(a[:2], b[:2]) for a, b in itertools.pairwise(approach)]
        assert all(step < APPROACH_STEP * 0.1 * 0.9 for step in steps)   # walked, never across a teleport
        assert len(event['route_near']) >= 2


def test_the_close_ups_draw_every_intervention_and_nothing_without_one(result, tmp_path):
    from intentionnet_eval.imitation.intervention_plot import plot_interventions
    from intentionnet_eval.imitation.worlds import load_world

    world = load_world(parse_world_spec('corridors:1@3')[0])
    report = {'episodes': {'straight': [result]}}
    picture = tmp_path / 'close_ups.png'
    drawn = plot_interventions(report, lambda name: (world.grid, world.planning_grid), picture, (1.1, 0.5))
    assert drawn == result['interventions'] > 0 and picture.stat().st_size > 10_000
    quiet = {'episodes': {'straight': [{**result, 'interventions_log': []}]}}
    assert plot_interventions(quiet, None, tmp_path / 'none.png', (1.1, 0.5)) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ['close_ups.png']


def test_the_evaluation_row_counts_interventions_by_cause_and_word(result):
    row = aggregate([result, {**result, 'interventions_log': []}])
    assert sum(row['interventions_by_cause'].values()) == result['interventions']
    assert sum(row['interventions_by_word'].values()) == result['interventions']


def test_a_contact_while_standing_at_the_goal_is_no_intervention_nor_a_collision():
    """The stop hold at the goal only records; the operator has nothing left to do there (it once counted 10
    unlogged interventions for a robot resting against a wall at the goal, and later a policy creeping along
    a wall during the wait after arriving counted a hundred collisions)."""
    from intentionnet_bridge.sim.spot_sim import SpotSim, StepInfo

    step = SpotSim.step

    contacts = []

    def touching_once_stopped(sim, linear: float, angular: float, lateral: float = 0.0) -> StepInfo:
        """The expert (no noise) commands exactly zero only at the goal: report a contact there."""
        info = step(sim, linear, angular, lateral)
        if (linear, angular) != (0.0, 0.0):
            return info
        contacts.append(info.time)
        return StepInfo(info.time, True, 'wall', info.layer, info.pose)

    result = short_route_on('corridors:1@3', 'expert', ((SpotSim, 'step', touching_once_stopped),))
    assert contacts and result['reached_goal'] and result['collisions'] == 0
    assert result['interventions'] == len(result['interventions_log']) == 0 and result['success']


@pytest.mark.parametrize('tolerance_m, reached', [(2.0, True), (1.2, False)])
def test_stopping_on_stop_short_of_the_goal_is_reached_within_the_goal_tolerance(tolerance_m, reached):
    """The planner says stop from the believed pose, which drifts: an operator calls a robot that stops 1.6 m
    short of the goal, in sight of it, there (as the demo does), and leads it on when the gap is wider (standing
    still there, it is stuck)."""
    result = short_route_on('corridors:1@3', 'expert', (), {'planner': {'goal_radius_m': 2.0},
                                                           'expert': {'goal_tolerance_m': 1.6},
                                                           'episode': {'goal_tolerance_m': tolerance_m}})
    assert result['reached_goal']
    assert result['success'] == reached and result['interventions'] == (0 if reached else 1)
    assert all(e['cause'] in ('stuck', 'lost') and e['word'] == 'stop' for e in result['interventions_log'])
    assert 1.2 < result['final_goal_distance_m'] < 2.0 if reached else result['final_goal_distance_m'] < 1.0


def test_a_learned_policy_stands_still_on_stop_as_the_controller_node_makes_it():
    """The evaluation drives a policy through the node's ControllerCore: on `stop` it commands zero without asking
    the network (whose stop head, trained on 2 % of the frames, creeps), and the memories start afresh; so does a
    turn round."""
    import math
    from types import SimpleNamespace

    from intentionnet_controller.controller_core import ControllerCore
    from intentionnet_eval.imitation.episode import Episode

    asked = []

    class Recording(Circling):
        def reset(self) -> None:
            asked.append('reset')

        def step(self, images, word: str) -> tuple[float, float]:
            asked.append(word)
            return super().step(images, word)

    core = ControllerCore(Recording(), math.inf, 0.0, turn_round_radps=0.9)
    episode = SimpleNamespace(sim=SimpleNamespace(time=0.0))
    states = [SimpleNamespace(word=word, turning_round=False) for word in ('forward', 'stop', 'left')]
    drive = [Episode._act(episode, core, (), None, state, None, None, 0.1) for state in states]
    assert drive == [(0.3, 0.8), (0.0, 0.0), (0.3, 0.8)] and asked == ['forward', 'reset', 'left']
    # while the tracker turns the robot round, it turns on the spot that way without asking the network
    turning = SimpleNamespace(word='right', turning_round=True)
    assert Episode._act(episode, core, (), None, turning, None, None, 0.1) == (0.0, -0.9)
    assert asked == ['forward', 'reset', 'left', 'reset']
