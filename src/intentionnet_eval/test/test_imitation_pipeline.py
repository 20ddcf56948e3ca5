"""`generate` writes bags that `dataset build` reads; a short DAgger round runs end to end on a tiny world."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import yaml
from rosbags.highlevel import AnyReader

from intentionnet_controller.checkpoint import trained_intention_rule
from intentionnet_controller.dataset import build_dataset
from intentionnet_eval.imitation.config import load_imitation_config
from intentionnet_eval.imitation.dagger_command import evaluation_key, round_worlds, run_dagger
from intentionnet_eval.imitation.generate_command import generate
from intentionnet_eval.imitation.worlds import WorldError, parse_world_spec
from intentionnet_planner.search.config import PlannerConfig

MODELS = Path(__file__).resolve().parents[3] / 'models'
SHORT_ROUTES = {'train': {'min_length_m': 12.0, 'max_length_m': 25.0, 'min_turns': 1},
                'eval': {'min_length_m': 12.0, 'max_length_m': 25.0, 'min_turns': 1}}
TINY_CONTROLLER = {
    'model': {'architecture': 'decision', 'image_size': 32, 'stem_widths': [8, 8], 'block_widths': [8, 8],
              'head_pool': 1, 'head_hidden': 16},
    'training': {'sequence_length': 10, 'k1': 5, 'k2': 5, 'batch_size': 4, 'epochs': 1, 'lr_milestones': [5],
                 'threads': 1, 'val_fraction': 0.2},
    'dataset': {'image_size': 32, 'frame_stride': 1},
}


@pytest.fixture(scope='module')
def config(tmp_path_factory) -> tuple[Path, dict]:
    """A config with short routes, small images and a tiny controller, written as YAML."""
    path = tmp_path_factory.mktemp('config') / 'imitation.yaml'
    path.write_text(yaml.safe_dump({'sim': {'image_width': 32, 'image_height': 32}, 'routes': SHORT_ROUTES,
                                    'episode': {'record_lpe': True, 'lpe_size_px': 32, 'min_speed_mps': 0.3,
                                                'time_slack_s': 15.0},
                                    'controller': TINY_CONTROLLER}))
    return path, load_imitation_config(path)


@pytest.fixture(scope='module')
def demonstrations(config, tmp_path_factory) -> tuple[Path, dict]:
    """Two expert episodes recorded by two worker processes."""
    out = tmp_path_factory.mktemp('demos')
    summary = generate(parse_world_spec('corridors:1,offices:1@1'), 2, out, config[1], seed=3, workers=2,
                       dart_scale=1.0, progress=False)
    return out, summary


def test_generate_records_the_teleoperation_schema(demonstrations):
    out, summary = demonstrations
    bags = sorted(p for p in out.iterdir() if (p / 'metadata.yaml').is_file())
    assert len(bags) == 2 and summary['episodes'] == 2
    assert not (out / '.partial').exists()
    with AnyReader([bags[0]]) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
        image_conn = next(c for c in reader.connections if c.topic == '/camera/center/image_raw')
        _, stamp, raw = next(reader.messages(connections=[image_conn]))
        image = reader.deserialize(raw, image_conn.msgtype)
    image_type = 'sensor_msgs/msg/Image'
    assert topics == {'/camera/left/image_raw': image_type, '/camera/center/image_raw': image_type,
                      '/camera/right/image_raw': image_type, '/cmd_vel': 'geometry_msgs/msg/Twist',
                      '/intention/dlm': 'std_msgs/msg/String', '/intention/lpe': image_type,
                      '/odom': 'nav_msgs/msg/Odometry'}
    assert len(set(counts.values())) == 1   # one of each per control step
    assert image.encoding == 'rgb8' and (image.height, image.width) == (32, 32)
    assert image.header.stamp.sec * 10**9 + image.header.stamp.nanosec == stamp
    manifest = json.loads((out / 'generate.json').read_text())
    assert all(episode['reached_goal'] for episode in manifest['episodes'])   # DART noise may cost a collision
    assert manifest['episodes'][0]['steps'] == counts['/cmd_vel']
    assert manifest['summary']['frames'] == sum(e['steps'] for e in manifest['episodes'])


def test_dataset_build_reads_generated_bags(demonstrations, config, tmp_path):
    out, summary = demonstrations
    bags = sorted(str(p) for p in out.iterdir() if (p / 'metadata.yaml').is_file())
    built = build_dataset(bags, tmp_path / 'data', config[1]['controller'], progress=False)
    assert built['frames'] == summary['frames']
    assert set(built['intentions']) >= {'forward', 'stop'}
    rule = PlannerConfig.from_mapping(config[1]['planner'], 'planner').intention_rule()
    assert json.loads((tmp_path / 'data' / 'dataset.json').read_text())['intention_rule'] == rule


def test_a_checkpoint_trained_under_another_intention_rule_is_not_driven(config, tmp_path):
    payload = torch.load(MODELS / 'decision_sim.pt', weights_only=True)
    rule = PlannerConfig.from_mapping(config[1]['planner'], 'planner').intention_rule()
    payload['dataset']['intention_rule'] = rule
    torch.save(payload, tmp_path / 'same.pt')
    assert trained_intention_rule(tmp_path / 'same.pt') == rule
    payload['dataset']['intention_rule'] = {**rule, 'max_influence_radius_m': 17.0}
    torch.save(payload, tmp_path / 'early.pt')
    result = subprocess.run([sys.executable, '-m', 'intentionnet_bringup.cli', 'evaluate-policy', '--checkpoint',
                             str(tmp_path / 'early.pt'), '--no-expert', '--config', str(config[0])],
                            capture_output=True, text=True)
    assert result.returncode == 2
    assert 'early.pt: trained on intentions issued under another rule than these planner settings' in result.stderr
    assert 'max_influence_radius_m: 17.0 -> 5.0' in result.stderr


def test_generate_command_line_rejects_a_bad_world_spec(tmp_path):
    result = subprocess.run([sys.executable, '-m', 'intentionnet_bringup.cli', 'generate', '--worlds', 'castles:2',
                             '--episodes', '1', '--out', str(tmp_path / 'x')], capture_output=True, text=True)
    assert result.returncode == 2 and 'unknown kind "castles"' in result.stderr
    assert not (tmp_path / 'x').exists()


def test_dagger_command_line_rejects_a_bad_moving_average_before_reading_anything(tmp_path):
    result = subprocess.run([sys.executable, '-m', 'intentionnet_bringup.cli', 'dagger', '--data',
                             str(tmp_path / 'none'), '--out', str(tmp_path / 'run'), '--ema-decay', '1.5'],
                            capture_output=True, text=True)
    assert result.returncode == 2 and '--ema-decay must be in [0, 1), got 1.5' in result.stderr
    assert not (tmp_path / 'run').exists()


def tiny_plan(**changes) -> dict:
    """A DAgger plan of one-episode rounds and one-epoch training, in process."""
    return {'rounds': 1, 'episodes': 1, 'worlds': parse_world_spec('corridors:1@7'),
            'eval_worlds': parse_world_spec('heldout:1'), 'eval_episodes': 1, 'epochs': 1,
            'epochs_per_round': 1, 'max_minutes': None, 'learning_rate': None, 'ema_decay': None, 'seed': 0,
            'workers': 1, 'localisation': 'truth',
            'fresh_worlds': True, **changes}


def test_generate_and_dagger_record_with_the_localisation_asked_for_and_check_its_name(config, tmp_path, monkeypatch):
    """An LPE policy is evaluated on an LPE drawn from drifting odometry; its data can be recorded on one too."""
    from intentionnet_common.config import ConfigError
    from intentionnet_eval.imitation import runner
    from intentionnet_eval.imitation.dagger_command import DaggerError, collect

    jobs = []
    monkeypatch.setattr(runner, 'run_jobs', lambda batch, *args, **kwargs: jobs.extend(batch) or [])
    with pytest.raises(DaggerError, match='every episode failed'):
        collect(config[1], tiny_plan(episodes=3, localisation='odometry'), MODELS / 'lpe_sim.pt',
                tmp_path / 'bags', 0.1, 1, progress=False)
    assert [job.localisation for job in jobs] == ['odometry'] * 3 and {job.driver for job in jobs} == {'mixture'}
    jobs.clear()
    monkeypatch.setattr(runner, 'run_jobs', lambda batch, *args, **kwargs: jobs.extend(batch) or [])
    summary = generate(parse_world_spec('corridors:1'), 2, tmp_path / 'demos', config[1], seed=0, workers=1,
                       dart_scale=0.0, progress=False, localisation='odometry')
    assert [job.localisation for job in jobs] == ['odometry'] * 2 and summary['localisation'] == 'odometry'
    bad = tmp_path / 'bad.yaml'
    bad.write_text('dagger: {localisation: gps}\n')
    with pytest.raises(ConfigError, match=r'"dagger\.localisation" must be one of truth, odometry, scan'):
        load_imitation_config(bad)


def test_a_dagger_round_runs_end_to_end(demonstrations, config, tmp_path):
    out, _ = demonstrations
    plan = tiny_plan()
    bags = sorted(p for p in out.iterdir() if (p / 'metadata.yaml').is_file())
    log = run_dagger(config[1], plan, bags, tmp_path / 'run', None, progress=False)
    assert [entry['round'] for entry in log['rounds']] == [0, 1]
    first, second = log['rounds']
    assert second['expert_share'] == config[1]['dagger']['expert_share'][0]
    assert second['collected']['episodes'] == 1 and second['bags'] == len(bags) + 1
    collected = json.loads((tmp_path / 'run' / 'round_1' / 'collected.json').read_text())
    assert collected['episodes'][0]['world'] == 'corridors-8'   # round 1's own layout, not the spec's seed 7
    assert second['training']['epochs_done'] == first['training']['epochs_done'] + 1
    for entry in log['rounds']:
        row = entry['closed_loop'][f'round_{entry["round"]}']
        assert row['episodes'] == 1 and 0.0 <= row['success_rate'] <= 1.0
    assert (tmp_path / 'run' / 'best_closed_loop.pt').is_file()
    assert json.loads((tmp_path / 'run' / 'dagger.json').read_text())['best_round'] == log['best_round']


def test_fresh_worlds_give_every_round_new_layouts_and_keep_floor_plans(tmp_path):
    plan_yaml = tmp_path / 'plan.yaml'
    plan_yaml.write_text('image: plan.png\n')
    sources = parse_world_spec(f'train:3@100,{plan_yaml}')
    round_2 = round_worlds(sources, 2)
    assert [s.seed for s in round_2[:3]] == [108, 109, 110] and [s.kind for s in round_2] == [s.kind for s in sources]
    assert round_2[3] == sources[3]
    assert not {s.seed for s in round_worlds(sources, 1)[:3]} & {s.seed for s in round_2[:3]}
    with pytest.raises(WorldError, match='validation range'):
        round_worlds(parse_world_spec('train:10@899980'), 3)


def test_dagger_goes_on_from_an_earlier_run_with_its_own_round_numbers(demonstrations, config, tmp_path):
    out, _ = demonstrations
    plan = tiny_plan(rounds=0, eval_worlds=parse_world_spec('corridors:1@9'))
    bags = sorted(p for p in out.iterdir() if (p / 'metadata.yaml').is_file())
    first = run_dagger(config[1], plan, bags, tmp_path / 'first', None, progress=False)
    checkpoint = Path(first['rounds'][0]['checkpoint'])
    later = run_dagger(config[1], {**plan, 'rounds': 1, 'first_round': 2, 'learning_rate': 2e-5}, bags,
                       tmp_path / 'later', checkpoint, progress=False)
    assert [entry['round'] for entry in later['rounds']] == [2, 3]
    evaluated, trained = later['rounds']
    assert 'training' not in evaluated and evaluated['checkpoint'] == str(checkpoint)
    # The first run evaluated that very checkpoint the same way: its row is reused, not driven again.
    assert evaluated['evaluation_reused_from'] == str((tmp_path / 'first' / 'dagger.json').resolve())
    assert evaluated['closed_loop']['round_2'] == first['rounds'][0]['closed_loop']['round_0']
    assert not (tmp_path / 'later' / 'round_2' / 'evaluation.json').exists()
    assert (tmp_path / 'later' / 'round_3' / 'evaluation.json').is_file()
    assert evaluation_key(checkpoint, {**plan, 'eval_episodes': 2}, config[1]) != evaluated['evaluation_key']
    default_round = {**config[1], 'planner': {**config[1]['planner'], 'turn_round_deg': PlannerConfig().turn_round_deg}}
    assert evaluation_key(checkpoint, plan, default_round) == evaluated['evaluation_key']   # planner settings resolved
    assert evaluation_key(checkpoint, plan, {**default_round, 'planner': {'turn_round_deg': 150.0}}) != \
        evaluated['evaluation_key']
    mirrored = {**default_round, 'episode': {**default_round['episode'], 'mirror_average': True}}
    assert evaluation_key(checkpoint, plan, mirrored) != evaluated['evaluation_key']   # run otherwise: driven again
    # Evaluated on other worlds, the earlier checkpoint is driven again and its episodes kept in its round's folder.
    other = run_dagger(config[1], {**plan, 'first_round': 2, 'eval_worlds': parse_world_spec('corridors:1@11')}, bags,
                       tmp_path / 'other', checkpoint, progress=False)
    assert 'evaluation_reused_from' not in other['rounds'][0]
    assert (tmp_path / 'other' / 'round_2' / 'evaluation.json').is_file()
    shares = config[1]['dagger']['expert_share']
    assert trained['expert_share'] == shares[min(2, len(shares) - 1)]   # round 3's share, not round 1's
    groups = torch.load(tmp_path / 'later' / 'round_3' / 'train' / 'last.pt', weights_only=True)['optimizer']
    assert all(group['lr'] == pytest.approx(2e-5) for group in groups['param_groups'])   # --learning-rate


@pytest.fixture(scope='module')
def expert_and_pid(config):
    """The expert and the PID baseline on one route, and the controllers each progress report held."""
    from intentionnet_eval.imitation.evaluate_command import evaluate

    baselines = Path(__file__).resolve().parents[3] / 'config' / 'baselines.yaml'
    finished = []   # the controllers each progress report holds, as --out's .partial.json gets them
    report = evaluate({'expert': None, 'pid': ('pid', str(baselines))}, parse_world_spec('corridors:1@11'), 1,
                      config[1], seed=5, workers=1, localisation='odometry', progress=False,
                      on_controller=lambda so_far: finished.append(list(so_far['controllers'])))
    return report, finished


def test_the_classical_baselines_drive_the_same_evaluation_routes(expert_and_pid):
    report, finished = expert_and_pid
    assert finished == [['expert'], ['expert', 'pid']]
    expert, pid = (report['episodes'][name][0] for name in ('expert', 'pid'))
    assert expert['route_length_m'] == pid['route_length_m']   # the same route
    assert pid['driver'] == 'baseline' and pid['reached_goal'], pid


def test_a_checkpoint_is_compared_with_an_earlier_report_of_the_same_routes_only(expert_and_pid, config, tmp_path):
    from intentionnet_common.config import ConfigError
    from intentionnet_eval.imitation.evaluate_command import (
        compare_checkpoints,
        earlier_controller,
        put_first,
        table,
    )
    from intentionnet_eval.imitation.report_settings import evaluation_settings, settings_digest

    earlier, _ = expert_and_pid
    (tmp_path / 'earlier.json').write_text(json.dumps(earlier))
    settings = evaluation_settings(parse_world_spec('corridors:1@11'), 1, 5, 'odometry', config[1])
    assert settings_digest(settings) == earlier['settings_sha256'] and settings == earlier['settings']
    label, row, episodes = earlier_controller(f'{tmp_path / "earlier.json"}:expert', settings)
    assert label == 'expert (earlier.json)' and episodes == earlier['episodes']['expert']
    now = {'controllers': {'pid': earlier['controllers']['pid']}, 'episodes': {'pid': earlier['episodes']['pid']}}
    put_first(now, label, row, episodes)
    assert list(now['controllers']) == [label, 'pid']
    assert compare_checkpoints(now, [label, 'pid'])[f'pid - {label}']['routes'] == 1
    long_label = 'expert (an_earlier_report_with_a_long_name.json)'   # the table names it in full
    assert f'\n{long_label} ' in table({**earlier, 'controllers': {long_label: row}, 'comparisons': {}})
    other_seed = evaluation_settings(parse_world_spec('corridors:1@11'), 1, 6, 'odometry', config[1])
    with pytest.raises(ConfigError, match='drove other worlds, routes or settings than this run: seed: 5 there, 6'):
        earlier_controller(str(tmp_path / 'earlier.json'), other_seed)
    with pytest.raises(ConfigError, match=r'no controller "dwa" in .* \(it holds: expert, pid\)'):
        earlier_controller(f'{tmp_path / "earlier.json"}:dwa', settings)
    before = {**earlier, 'settings': {k: v for k, v in earlier['settings'].items() if k != 'scan_matching'}}
    before['settings_sha256'] = settings_digest(before['settings'])      # written before scan matching existed
    (tmp_path / 'earlier.json').write_text(json.dumps(before))
    command = [sys.executable, '-m', 'intentionnet_bringup.cli', 'evaluate-policy', '--config', str(config[0]),
               '--worlds', 'corridors:1@11', '--episodes-per-world', '1', '--localisation', 'odometry', '--no-expert',
               '--baseline', 'pid', '--baselines-config', str(Path(__file__).resolve().parents[3] / 'config' /
                                                               'baselines.yaml'),
               '--against', f'{tmp_path / "earlier.json"}:expert', '--json']
    result = subprocess.run([*command, '--seed', '5'], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr[-2000:]
    assert list(json.loads(result.stdout)) == ['expert (earlier.json)', 'pid']
    assert 'settings added since the report, taken at their defaults: scan_matching = {' in result.stderr
    result = subprocess.run([*command, '--seed', '6'], capture_output=True, text=True)
    assert result.returncode == 2 and 'drove other worlds, routes or settings' in result.stderr


def test_several_seeds_pool_the_routes_each_seed_alone_would_drive(expert_and_pid, config):
    from intentionnet_eval.imitation.evaluate_command import evaluate, table
    from intentionnet_eval.imitation.report_settings import evaluation_settings, settings_digest

    alone, _ = expert_and_pid   # seed 5
    worlds = parse_world_spec('corridors:1@11')
    pooled = evaluate({'expert': None}, worlds, 1, config[1], seed=(6, 5), workers=2, localisation='odometry',
                      progress=False)
    episodes = pooled['episodes']['expert']
    assert [(e['index'], e['seed']) for e in episodes] == [(0, 6), (1, 5)]
    same = {key: episodes[1][key] for key in ('route_length_m', 'success', 'interventions', 'driven_m')}
    assert same == {key: alone['episodes']['expert'][0][key] for key in same}
    assert episodes[0]['route_length_m'] != episodes[1]['route_length_m']   # seed 6 draws another route
    assert pooled['seed'] == [6, 5] and pooled['controllers']['expert']['episodes'] == 2
    assert table(pooled).startswith('1 worlds x 1 routes x 2 seeds (2 routes), intentions from odometry')
    assert table(alone).startswith('1 worlds x 1 routes, intentions')
    assert settings_digest(evaluation_settings(worlds, 1, (5,), 'odometry', config[1])) == alone['settings_sha256']
    assert settings_digest(evaluation_settings(worlds, 1, (5, 6), 'odometry', config[1])) != pooled['settings_sha256']


def test_evaluate_policy_refuses_a_seed_named_twice(config):
    result = subprocess.run([sys.executable, '-m', 'intentionnet_bringup.cli', 'evaluate-policy', '--config',
                             str(config[0]), '--worlds', 'corridors:1@11', '--seed', '7', '8', '7'],
                            capture_output=True, text=True)
    assert result.returncode == 2 and '--seed 7 8 7 names a seed twice' in result.stderr


def test_generate_goes_on_past_a_failing_episode_and_names_it(config, tmp_path, monkeypatch):
    from intentionnet_eval.imitation import episode as episode_module

    drive = episode_module.Episode.run
    calls = []

    def fail_the_second(self, route, policy, recorder=None):
        calls.append(route)
        if len(calls) == 2:
            raise RuntimeError('the simulator lost the robot')
        return drive(self, route, policy, recorder)

    monkeypatch.setattr(episode_module.Episode, 'run', fail_the_second)
    summary = generate(parse_world_spec('corridors:1@21'), 3, tmp_path, config[1], seed=4, workers=1,
                       dart_scale=0.0, progress=False)
    manifest = json.loads((tmp_path / 'generate.json').read_text())
    assert summary['episodes'] == 2 and [e['index'] for e in manifest['episodes']] == [0, 2]
    assert summary['failed'] == ['episode 1 on corridors-21 (seed 4) failed: RuntimeError: the simulator lost the '
                                 'robot']
    assert manifest['failed'][0]['index'] == 1 and 'fail_the_second' in manifest['failed'][0]['traceback']
    bags = sorted(p.name for p in tmp_path.iterdir() if (p / 'metadata.yaml').is_file())
    assert len(bags) == 2 and not any(name.startswith('episode_00001') for name in bags)
    assert not any((tmp_path / '.partial').glob('*'))   # the failed episode's bag was removed, not left half-written


def test_an_evaluation_stops_on_a_failing_episode_rather_than_report_without_it(config, tmp_path):
    from intentionnet_eval.imitation.evaluate_command import evaluate
    from intentionnet_eval.imitation.runner import EpisodeError

    broken = tmp_path / 'broken_plan.yaml'
    broken.write_text('image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n')
    with pytest.raises(EpisodeError, match=r'evaluate expert: episode 1 on floorplan-broken_plan \(seed 5\) failed'):
        evaluate({'expert': None}, parse_world_spec(f'corridors:1@11,{broken}'), 1, config[1], seed=5, workers=1,
                 localisation='truth', progress=False)


def test_dagger_goes_on_from_a_released_checkpoint_with_a_new_run_from_its_weights(demonstrations, config, tmp_path):
    from intentionnet_eval.imitation.release import release_checkpoint

    out, _ = demonstrations
    plan = tiny_plan(rounds=0, eval_worlds=parse_world_spec('corridors:1@9'))
    bags = sorted(p for p in out.iterdir() if (p / 'metadata.yaml').is_file())
    first = run_dagger(config[1], plan, bags, tmp_path / 'first', None, progress=False)
    released = tmp_path / 'models' / 'decision_sim.pt'   # weights only, no run folder beside it
    released.parent.mkdir()
    release_checkpoint(Path(first['rounds'][0]['checkpoint']), released)
    later = run_dagger(config[1], {**plan, 'rounds': 1, 'first_round': 1, 'learning_rate': 3e-5, 'ema_decay': 0.9},
                       bags, tmp_path / 'later', released, progress=False)
    trained = torch.load(tmp_path / 'later' / 'round_2' / 'train' / 'last.pt', weights_only=True)
    assert trained['initialised_from']['path'] == str(released)
    assert trained['training_config']['ema_decay'] == 0.9 and 'training_state_dict' in trained   # the average
    assert later['rounds'][1]['training']['epochs_done'] == 1   # its own epochs, counted from its start
    assert all(group['lr'] == pytest.approx(3e-5) for group in trained['optimizer']['param_groups'])
