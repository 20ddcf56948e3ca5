import argparse
import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from intentionnet_common.config import ConfigError
from intentionnet_common.geometry import Pose2D
from intentionnet_eval.eval_command import register
from intentionnet_eval.suites import maps
from intentionnet_eval.suites.config import load_eval_config
from intentionnet_eval.suites.drivers import Observation
from intentionnet_eval.suites.routes import plan_through, polyline_length, single_layer_route

ROOT = Path(__file__).resolve().parents[3]

# Tinier than --quick's own subset, so the package's tests stay fast; the learned rows point at absent files.
TINY = {
    'checkpoints': {'dlm': 'models/absent_decision.pt', 'lpe': 'models/absent_lpe.pt'},
    'sim': {'image_width': 32, 'image_height': 32},
    'controllers': {'controllers': ['dlm', 'pid', 'dwa']},
    'scenarios': {'controllers': ['pid', 'dwa']},
    'robustness': {'controllers': ['dwa', 'dlm']},
    'long_range': {'controllers': ['dwa']},
    'quick': {'max_route_m': 8.0, 'tasks': ['b'], 'corridor_length_m': 9.0, 'pedestrian_attempts': 1, 'bins': 1,
              'variants': ['scaled_1.5']},
}


@pytest.fixture(autouse=True)
def _single_thread_and_headless(monkeypatch):
    monkeypatch.setenv('MUJOCO_GL', os.environ.get('MUJOCO_GL', 'egl'))
    monkeypatch.setenv('INTENTIONNET_ROOT', str(ROOT))
    import torch

    torch.set_num_threads(1)


def run_suite(tmp_path: Path, suite: str, *extra: str, overrides: dict | None = None) -> int:
    config = tmp_path / 'eval.yaml'
    base = yaml.safe_load((ROOT / 'config' / 'eval.yaml').read_text())
    for key, value in {**TINY, **(overrides or {})}.items():
        base[key] = {**base[key], **value} if isinstance(value, dict) else value
    config.write_text(yaml.safe_dump(base))
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(['eval', suite, '--quick', '--json', '--config', str(config),
                              '--out', str(tmp_path / 'out'), *extra])
    return args.func(args)


def load(tmp_path: Path, suite: str) -> dict:
    return json.loads((tmp_path / 'out' / suite / 'results.json').read_text())


def test_controllers_quick_saves_table_plots_config_and_says_when_a_checkpoint_is_missing(tmp_path, capsys):
    assert run_suite(tmp_path, 'controllers', '--seed', '3') == 0
    printed = json.loads(capsys.readouterr().out)
    results = load(tmp_path, 'controllers')
    assert results['seed'] == 3 and results['quick'] and results['config']['quick']['max_route_m'] == 8.0
    assert results['checkpoints']['dlm']['sha256'] is None
    rows = {r['controller']: r for r in results['rows']}
    assert printed['rows'] == json.loads(json.dumps(results['rows']))
    assert not rows['dlm']['available'] and 'absent_decision.pt not found' in rows['dlm']['reason']
    for name in ('pid', 'dwa'):
        assert rows[name]['available'] and rows[name]['trials'] == 1
        assert rows[name]['success_rate'] == 1.0 and rows[name]['mean_execution_time_s'] > 5.0
    table = (tmp_path / 'out' / 'controllers' / 'table.md').read_text()
    assert '| (b) |' in table and 'n/a [0]' in table and 'not found' in table
    assert (tmp_path / 'out' / 'controllers' / 'trajectories.png').stat().st_size > 10_000
    assert (tmp_path / 'out' / 'controllers' / 'interventions.png').exists()


def test_scenarios_quick_pid_hits_the_pedestrian_and_the_bin_but_gets_put_back_on_the_path(tmp_path):
    assert run_suite(tmp_path, 'scenarios', '--trials', '1') == 0
    rows = {(r['scenario'], r['controller']): r for r in load(tmp_path, 'scenarios')['rows']}
    pid_pedestrian, pid_bins = rows[('pedestrian', 'pid')], rows[('bins', 'pid')]
    assert pid_pedestrian['events'] == 1 and pid_pedestrian['events_avoided'] == 0
    assert pid_bins['events'] == 1 and pid_bins['events_avoided'] == 0
    assert pid_bins['mean_interventions'] >= 1 and pid_bins['trials_detail'][0]['reached']
    assert rows[('pedestrian', 'dwa')]['available']


def test_robustness_quick_plans_on_the_wrong_map_and_judges_in_the_true_world(tmp_path):
    assert run_suite(tmp_path, 'robustness') == 0
    rows = {(r['variant'], r['controller']): r for r in load(tmp_path, 'robustness')['rows']}
    assert rows[('scaled_1.5', 'dwa')]['available'] and not rows[('scaled_1.5', 'dlm')]['available']
    detail = rows[('scaled_1.5', 'dwa')]['trials_detail'][0]
    assert detail['path_length_m'] > 4.0


def test_long_range_quick_runs_on_the_demo_site_with_drifting_odometry(tmp_path):
    assert run_suite(tmp_path, 'long-range') == 0
    row = load(tmp_path, 'long-range')['rows'][0]
    assert row['route'] == 'route_1' and row['layers'] == ['lab_l2']
    assert row['available'] and row['mean_final_drift_m'] is not None and row['mean_final_drift_m'] >= 0.0


def test_bad_configuration_is_reported_with_the_key(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({'controllers': {'controllers': ['dlm', 'teb']}}))
    with pytest.raises(ConfigError, match=r'controllers\.controllers.*teb'):
        load_eval_config(bad, ROOT)
    node = tmp_path / 'controller.yaml'
    node.write_text('/**:\n  ros__parameters:\n    turn_round_radps: 9.0\n')
    bad.write_text(yaml.safe_dump({'controller': str(node)}))
    with pytest.raises(ConfigError, match=r'controller\.yaml: "turn_round_radps" must be in'):
        load_eval_config(bad, ROOT)   # read before any trial runs
    bad.write_text(yaml.safe_dump({'robustness': {'variants': ['upside_down']}}))
    with pytest.raises(ConfigError, match='upside_down'):
        load_eval_config(bad, ROOT)
    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(['eval', 'controllers', '--config', str(bad), '--out', str(tmp_path)])
    assert args.func(args) == 2
    assert 'upside_down' in capsys.readouterr().err


def test_table1_tasks_plan_and_grow_in_difficulty():
    from intentionnet_planner.search.config import PlannerConfig

    turns = {}
    for name, make in maps.TABLE1_TASKS.items():
        task = make()
        path = plan_through(task.grid, task.waypoints, PlannerConfig())
        assert polyline_length(path) > 50.0
        route = single_layer_route(task.grid.map_id, path, PlannerConfig())
        turns[name] = sum(i.word in ('left', 'right') for i in route.intentions)
    assert turns['a'] <= 2 < turns['b'] and turns['c'] >= 8 and turns['e'] >= 8


def test_table1_routes_are_centred_as_the_planner_node_centres_them():
    from dataclasses import replace

    from intentionnet_planner.search.centring import clearance_at
    from intentionnet_planner.search.config import PlannerConfig

    task = maps.TABLE1_TASKS['a']()             # a 4 m curving corridor: A* cuts its bends
    field = task.grid.clearance()

    def clearance(config):
        path = plan_through(task.grid, task.waypoints, config)
        return clearance_at(path, field, task.grid.resolution, task.grid.origin)

    centred, hugging = clearance(PlannerConfig()), clearance(replace(PlannerConfig(), centre_clearance_m=0.0))
    assert np.median(centred) > np.median(hugging) + 0.3
    assert centred.min() >= hugging.min() - task.grid.resolution


def test_office_variants_are_wrong_in_the_ways_table3_says():
    truth = maps.office()
    variants = maps.office_variants(truth)
    for name, aspect in (('scaled_1.5', 1.5), ('scaled_1.33', 4 / 3)):
        rows, cols = variants[name].grid.free.shape
        assert cols / rows == pytest.approx(aspect, rel=0.01)
    assert variants['no_obstacles'].grid.free.sum() > truth.grid.free.sum()   # the furniture is gone
    sketch = variants['hand_drawn']
    assert sketch.grid.free.shape != truth.grid.free.shape
    points = [(3, 8), (20, 16), (37, 17), (10, 4)]
    ratios = [np.hypot(*np.subtract(sketch.to_map(*a), sketch.to_map(*b))) / np.hypot(*np.subtract(a, b))
              for i, a in enumerate(points) for b in points[i + 1:]]
    assert max(ratios) / min(ratios) > 1.1   # relative distances are inconsistent, not just rescaled
    start = sketch.to_map(*truth.waypoints[0])
    assert sketch.grid.is_free(*start)   # ... but the start still lands in the sketch's corridor


def tiny_checkpoint(path: Path, architecture: str, **dataset) -> Path:
    """An untrained, very small controller: enough to drive the learned-row code path end to end."""
    import torch

    from intentionnet_controller.checkpoint import checkpoint_dict, save_checkpoint
    from intentionnet_controller.config import model_config_only
    from intentionnet_controller.models import build_model

    torch.manual_seed(0)
    config = model_config_only({'architecture': architecture, 'image_size': 32, 'stem_widths': [8],
                                'block_widths': [8], 'head_hidden': 16, 'lpe_widths': [8, 8]})
    save_checkpoint(path, checkpoint_dict(build_model(config).eval(), config, dataset={'frame_stride': 1, **dataset}))
    return path


def test_learned_rows_run_through_load_policy_and_record_the_checkpoint_hash(tmp_path):
    from intentionnet_common.files import file_sha256

    dlm = tiny_checkpoint(tmp_path / 'dlm.pt', 'decision')
    lpe = tiny_checkpoint(tmp_path / 'lpe.pt', 'intentionnet_lpe')
    models = {'checkpoints': {'dlm': str(dlm), 'lpe': str(lpe)}, 'controllers': {'controllers': ['dlm', 'lpe']}}
    assert run_suite(tmp_path, 'controllers', overrides=models) == 0
    results = load(tmp_path, 'controllers')
    assert results['checkpoints']['dlm']['sha256'] == file_sha256(dlm)
    node = yaml.safe_load((ROOT / 'config' / 'controller.yaml').read_text())['/**']['ros__parameters']
    ran_as = results['controller_node_params']
    assert ran_as['path'] == str(ROOT / 'config' / 'controller.yaml')
    assert {k: ran_as[k] for k in ('turn_round_radps', 'mirror_average')} == \
        {k: node[k] for k in ('turn_round_radps', 'mirror_average')}
    rows = {r['controller']: r for r in results['rows']}
    for name in ('dlm', 'lpe'):
        assert rows[name]['available'] and rows[name]['trials'] == 1
        assert rows[name]['trials_detail'][0]['reached'] or rows[name]['trials_detail'][0]['interventions'] > 0


def test_learned_rows_are_run_as_the_controller_node_runs_them_under_its_parameter_file(tmp_path):
    from intentionnet_eval.suites.drivers import PolicyDriver

    params = tmp_path / 'controller.yaml'
    params.write_text('/**:\n  ros__parameters:\n    turn_round_radps: 0.9\n    mirror_average: true\n')
    rng = np.random.default_rng(0)
    images = tuple(rng.integers(0, 255, (32, 32, 3), dtype=np.uint8) for _ in range(3))
    lpe_image = rng.integers(0, 255, (64, 64, 3), dtype=np.uint8)

    def sees(word: str, turning_round: bool = False) -> Observation:
        return Observation(0.0, 0.1, 'map', Pose2D(0.0, 0.0, 0.0), word, np.zeros((2, 2)), images, lpe_image,
                           turning_round=turning_round)

    for architecture in ('decision', 'intentionnet_lpe'):
        driver = PolicyDriver(architecture, tiny_checkpoint(tmp_path / f'{architecture}.pt', architecture), params,
                              {})
        assert driver.policy.mirror_average
        assert driver.act(sees('left', turning_round=True)) == (0.0, 0.9)   # on the spot, the word's side
        assert driver.act(sees('right', turning_round=True)) == (0.0, -0.9)
        assert driver.act(sees('left')) != (0.0, 0.9)                      # a junction ahead: the network
    assert driver.act(sees('stop')) != (0.0, 0.0)   # an LPE image steers to the goal; the word only gives a side
    dlm = PolicyDriver('dlm', tmp_path / 'decision.pt', params, {})
    assert dlm.act(sees('stop')) == (0.0, 0.0) and dlm.core.overrides['stop'] == 1


def test_a_checkpoint_the_controller_node_would_not_drive_has_no_learned_row(tmp_path):
    from intentionnet_eval.suites.common import UnavailableError
    from intentionnet_eval.suites.drivers import PolicyDriver

    checkpoint = tiny_checkpoint(tmp_path / 'dlm.pt', 'decision', intention_rule={'turn_threshold_deg': 20.0})
    with pytest.raises(UnavailableError, match=r'dlm\.pt: .*its DLM rule .*turn_threshold_deg: 20\.0 -> 35\.0'):
        PolicyDriver('dlm', checkpoint, ROOT / 'config' / 'controller.yaml', {'turn_threshold_deg': 35.0})


def densified(corners: np.ndarray, step_m: float = 0.1) -> np.ndarray:
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(corners, axis=0), axis=1))])
    at = np.linspace(0.0, s[-1], int(s[-1] / step_m) + 1)
    return np.stack([np.interp(at, s, corners[:, 0]), np.interp(at, s, corners[:, 1])], axis=1)


@pytest.mark.parametrize('turn_back_m', [0.0, 3.0])
def test_a_robot_turning_back_short_of_a_dead_end_is_judged_along_the_way_out(tmp_path, turn_back_m):
    # The route runs into a dead end and back; the robot is told to turn back turn_back_m before its end, as a
    # controller may. The judge follows it out as the planner's tracker does, and the goal is reached untouched.
    from intentionnet_eval.suites.closed_loop import PlannerSide, ReferenceLeg, TruthLocalisation, run_trial
    from intentionnet_eval.suites.common import make_context

    ctx = make_context('controllers', load_eval_config(None, ROOT), ROOT, 0, True, None, tmp_path)
    grid = maps.Canvas(26.0, 10.0).room(1.0, 1.5, 25.0, 4.5).room(6.5, 4.0, 9.5, 9.0).grid('dead_end')
    corners = np.array([[3.0, 3.0], [22.0, 3.0], [8.0, 3.0], [8.0, 7.5]])   # into the dead end, out, up the side
    told = corners.copy()
    told[1, 0] -= turn_back_m
    reference = densified(corners)   # as dense as a planned path
    planner = PlannerSide(single_layer_route('dead_end', told, ctx.planner_config()), {'dead_end': grid},
                          ctx.planner_config())
    sim = ctx.sim(grid, None, 0)
    try:
        result = run_trial(sim, planner, [ReferenceLeg('dead_end', reference)], Pose2D(3.0, 3.0, 0.0),
                           ctx.driver('pid'), TruthLocalisation(), ctx.trial_settings(), noise_seed=[0, 0])
    finally:
        sim.close()
    assert result.reached and result.metrics.interventions == 0, result.metrics


def test_a_controller_standing_still_on_stop_where_the_planner_says_it_has_reached_the_goal(tmp_path):
    # The planner says stop within its goal radius of the end of its own route, which is simplified, trimmed and
    # planned on its map, so it can end short of the reference (Table 3's office: 1.4 m). A learned controller then
    # stands still, as the node makes it, and the operator calls that the goal, as in the demo.
    from dataclasses import replace

    from intentionnet_eval.suites.closed_loop import PlannerSide, ReferenceLeg, TruthLocalisation, run_trial
    from intentionnet_eval.suites.common import make_context

    class StandsOnStop:
        def __init__(self, driver):
            self.driver, self.needs = driver, driver.needs

        def reset(self):
            self.driver.reset()

        def intervened(self, pose):
            self.driver.intervened(pose)

        def act(self, obs):
            return (0.0, 0.0) if obs.word == 'stop' else self.driver.act(obs)

    ctx = make_context('controllers', load_eval_config(None, ROOT), ROOT, 0, True, None, tmp_path)
    grid = maps.Canvas(16.0, 6.0).room(1.0, 1.5, 15.0, 4.5).grid('corridor')
    reference = densified(np.array([[2.0, 3.0], [14.0, 3.0]]))
    planner = PlannerSide(single_layer_route('corridor', np.array([[2.0, 3.0], [13.4, 3.0]]), ctx.planner_config()),
                          {'corridor': grid}, ctx.planner_config())
    driver = StandsOnStop(ctx.driver('pid'))
    sim = ctx.sim(grid, None, 0)
    try:
        def trial(settings):
            return run_trial(sim, planner, [ReferenceLeg('corridor', reference)], Pose2D(2.0, 3.0, 0.0), driver,
                             TruthLocalisation(), settings, noise_seed=[0, 0])

        result = trial(ctx.trial_settings())
        too_strict = trial(replace(ctx.trial_settings(), goal_radius_m=1.0))
    finally:
        sim.close()
    assert result.reached and result.metrics.interventions == 0, result.metrics
    assert too_strict.metrics.interventions > 0   # the judge of before: standing on stop 1.4 m short was stuck
