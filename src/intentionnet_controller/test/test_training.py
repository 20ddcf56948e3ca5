"""TBPTT training: it over-fits a tiny set, resumes, stops on time and runs under torchrun with two CPU processes."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest
import torch
import yaml
from conftest import tiny_config

from intentionnet_common.files import file_sha256
from intentionnet_controller.checkpoint import CheckpointError
from intentionnet_controller.config import ConfigError, load_config
from intentionnet_controller.training import train

OVERFIT = {'val_fraction': 0.0, 'mirror_probability': 0.0, 'base_lr': 5e-4, 'weight_decay': 0.0,
           'colour_jitter': {'brightness': 0.0, 'contrast': 0.0, 'saturation': 0.0, 'hue': 0.0},
           'balance': {'enabled': False, 'min_share': 0.2, 'ratio': 1.0}}


def test_tbptt_overfits_a_tiny_sequence_set(dataset_dir, tmp_path):
    torch.manual_seed(0)
    config = tiny_config(**OVERFIT)
    config['model']['dropout'] = 0.0
    summary = train(config, dataset_dir, tmp_path / 'run', epochs=15, progress=False)
    losses = [record['train_loss'] for record in summary['history']]
    assert min(losses[-3:]) < 0.25 * losses[0], losses
    assert (tmp_path / 'run' / 'best.pt').is_file() and (tmp_path / 'run' / 'tensorboard').is_dir()


def test_resume_continues_and_a_used_folder_is_refused(dataset_dir, tmp_path):
    run = tmp_path / 'run'
    train(tiny_config(), dataset_dir, run, epochs=1, progress=False)
    with pytest.raises(ConfigError, match='already holds a run'):
        train(tiny_config(), dataset_dir, run, epochs=1, progress=False)
    summary = train(None, dataset_dir, run, epochs=2, resume=True, progress=False)
    assert summary['epochs_done'] == 2 and len(summary['history']) == 1
    assert torch.load(run / 'last.pt', weights_only=True)['epoch'] == 2


def test_resume_at_a_new_learning_rate(dataset_dir, tmp_path):
    run = tmp_path / 'run'
    train(tiny_config(), dataset_dir, run, epochs=1, progress=False)
    with pytest.raises(ConfigError, match='earlier weights'):
        train(tiny_config(), dataset_dir, tmp_path / 'new', epochs=1, progress=False, learning_rate=1e-5)
    train(None, dataset_dir, run, epochs=2, resume=True, progress=False, learning_rate=3e-5)
    groups = torch.load(run / 'last.pt', weights_only=True)['optimizer']['param_groups']
    assert all(group['lr'] == pytest.approx(3e-5) for group in groups)


def test_resume_at_a_new_dropout_rate(dataset_dir, tmp_path):
    run = tmp_path / 'run'
    train(tiny_config(), dataset_dir, run, epochs=1, progress=False)
    with pytest.raises(ConfigError, match='earlier weights'):
        train(tiny_config(), dataset_dir, tmp_path / 'new', epochs=1, progress=False, dropout=0.0)
    with pytest.raises(ConfigError, match=r'dropout 1\.0'):
        train(None, dataset_dir, run, epochs=2, resume=True, progress=False, dropout=1.0)
    train(None, dataset_dir, run, epochs=2, resume=True, progress=False, dropout=0.0)
    assert torch.load(run / 'last.pt', weights_only=True)['model_config']['dropout'] == 0.0
    assert json.loads((run / 'config.json').read_text())['model']['dropout'] == 0.0


def test_fine_tune_a_released_checkpoint_from_its_weights(dataset_dir, tmp_path):
    first = tmp_path / 'first'
    train(tiny_config(), dataset_dir, first, epochs=1, progress=False)
    released = tmp_path / 'released.pt'
    payload = torch.load(first / 'last.pt', weights_only=True)
    torch.save({k: v for k, v in payload.items() if k not in ('optimizer', 'scheduler')}, released)
    shutil.copyfile(released, (tmp_path / 'stripped').mkdir() or tmp_path / 'stripped' / 'last.pt')
    with pytest.raises(CheckpointError, match='--init-from'):
        train(None, dataset_dir, tmp_path / 'stripped', epochs=2, resume=True, progress=False)
    with pytest.raises(ConfigError, match='give one of them'):
        train(None, dataset_dir, first, epochs=2, resume=True, progress=False, init_from=released)
    other_widths = tiny_config()
    other_widths['model']['block_widths'] = [6, 6, 6]   # ignored: the released weights fix the network
    tuned = tmp_path / 'tuned'
    train(other_widths, dataset_dir, tuned, max_minutes=1e-4, progress=False, init_from=released,
          learning_rate=3e-5, dropout=0.0)
    start = torch.load(tuned / 'last.pt', weights_only=True)
    assert start['initialised_from'] == {'path': str(released), 'sha256': file_sha256(released)}
    assert start['model_config'] == {**payload['model_config'], 'dropout': 0.0} and start['epoch'] == 0
    # one Adam step at 3e-5 happened before the time limit: far closer than any fresh initialisation
    assert all(torch.allclose(start['state_dict'][k].float(), v.float(), atol=1e-3)
               for k, v in payload['state_dict'].items())
    assert all(group['lr'] == pytest.approx(3e-5) for group in start['optimizer']['param_groups'])
    train(None, dataset_dir, tuned, epochs=1, resume=True, progress=False)
    assert torch.load(tuned / 'last.pt', weights_only=True)['initialised_from'] == start['initialised_from']


def test_the_policy_is_the_moving_average_of_the_weights_and_resumes_with_them(dataset_dir, tmp_path):
    from intentionnet_controller import load_policy
    from intentionnet_eval.imitation.release import release_checkpoint

    plain = tmp_path / 'plain'
    train(tiny_config(**OVERFIT), dataset_dir, plain, epochs=1, progress=False)
    with pytest.raises(ConfigError, match=r'EMA decay 0\.5: only a decay'):
        train(tiny_config(), dataset_dir, tmp_path / 'new', epochs=1, progress=False, ema_decay=0.5)
    runs = {decay: shutil.copytree(plain, tmp_path / f'ema_{decay}') for decay in (1e-9, 0.5)}
    for decay, run in runs.items():
        train(None, dataset_dir, run, epochs=2, resume=True, progress=False, ema_decay=decay)
    start = torch.load(plain / 'last.pt', weights_only=True)
    follows, averaged = (torch.load(run / 'last.pt', weights_only=True) for run in runs.values())
    steps = averaged['global_step'] - start['global_step']
    assert steps > 1 and averaged['ema_updates'] == 1 + steps   # the average began at the resumed weights
    assert averaged['training_config']['ema_decay'] == 0.5
    for payload, same in ((follows, True), (averaged, False)):
        policy, raw = payload['state_dict'], payload['training_state_dict']
        assert all(torch.allclose(policy[k], raw[k], atol=1e-6) for k in policy) == same
    # the same updates either way: the decay changes only what is saved as the policy
    assert all(torch.equal(follows['training_state_dict'][k], v) for k, v in averaged['training_state_dict'].items())
    train(None, dataset_dir, runs[0.5], epochs=3, resume=True, progress=False)
    later = torch.load(runs[0.5] / 'last.pt', weights_only=True)
    assert later['ema_updates'] == averaged['ema_updates'] + later['global_step'] - averaged['global_step']
    released = tmp_path / 'released.pt'
    release_checkpoint(runs[0.5] / 'last.pt', released)
    kept = torch.load(released, weights_only=True)
    assert 'training_state_dict' not in kept
    assert all(torch.equal(kept['state_dict'][k], v) for k, v in later['state_dict'].items())
    load_policy(released)


def test_resume_on_another_dataset_keeps_its_own_best(dataset_dir, tmp_path):
    first = tmp_path / 'first'
    train(tiny_config(), dataset_dir, first, epochs=1, progress=False)
    aggregate = shutil.copytree(dataset_dir, tmp_path / 'aggregate')
    second = tmp_path / 'second'
    second.mkdir()
    last = torch.load(first / 'last.pt', weights_only=True)
    last['best_val_loss'] = -1.0   # unbeatable on the first dataset: only a reset lets the new round save best.pt
    torch.save(last, second / 'last.pt')
    train(None, aggregate, second, epochs=2, resume=True, progress=False)
    assert torch.load(second / 'best.pt', weights_only=True)['epoch'] == 2


def test_time_limit_stops_and_saves(dataset_dir, tmp_path):
    summary = train(tiny_config(), dataset_dir, tmp_path / 'run', epochs=1000, max_minutes=1e-4, progress=False)
    assert summary['stopped_by_time'] and summary['epochs_done'] == 0
    assert (tmp_path / 'run' / 'last.pt').is_file()


def test_torchrun_ddp_with_two_cpu_processes(dataset_dir, tmp_path):
    config = tmp_path / 'tiny.yaml'
    config.write_text(yaml.safe_dump(tiny_config()))
    env = {**os.environ, 'OMP_NUM_THREADS': '1'}
    for attempt in range(2):
        run = tmp_path / f'run{attempt}'
        done = subprocess.run([sys.executable, '-m', 'torch.distributed.run', '--standalone', '--nproc-per-node=2',
                               '-m', 'intentionnet_controller.training', '--config', str(config), '--data',
                               str(dataset_dir), '--out', str(run), '--epochs', '2', '--json'],
                              env=env, capture_output=True, text=True, timeout=240)
        # gloo's threads can abort a rank as its process exits (SIGABRT, this message; seen once in CI under load):
        # that teardown race alone is retried, once.
        if done.returncode == 0 or 'terminate called without an active exception' not in done.stderr:
            break
    assert done.returncode == 0, done.stderr[-3000:]
    summary = json.loads((run / 'summary.json').read_text())
    assert summary['world_size'] == 2 and summary['epochs_done'] == 2
    assert torch.load(run / 'best.pt', weights_only=True)['epoch'] >= 1


def test_split_holds_out_sequences_or_tails_and_short_tails_still_validate(dataset_dir):
    from intentionnet_controller.dataset import open_dataset
    from intentionnet_controller.training import Segment, split_segments, validation_windows

    data = open_dataset(dataset_dir)
    train_part, val_part = split_segments(data, 0.2, seed=0)  # two sequences: the tail of each is held out
    assert train_part == [Segment(0, 0, 20), Segment(1, 0, 16)] and val_part == [Segment(0, 20, 25), Segment(1, 16, 20)]
    assert validation_windows(val_part, length=10, shortest=5) == {10: [], 5: [(0, 20)]}


def test_only_the_linear_error_of_turns_on_the_spot_weighs_more():
    from intentionnet_controller.training import error_weights

    scale = torch.tensor([1.0, 1.0])
    # standing and turning at 0.9 rad/s either way; walking while turning; standing still; creeping while turning
    target = torch.tensor([[0.0, 0.9], [0.0, -0.9], [0.6, 0.9], [0.0, 0.0], [0.1, 0.6]])
    weights = error_weights(target, scale, {'linear_weight': 4.0, 'max_linear_mps': 0.05, 'min_angular_radps': 0.5})
    assert weights.tolist() == [[4.0, 1.0], [4.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0]]
    half_scale = error_weights(target / 2, scale * 2, {'linear_weight': 4.0, 'max_linear_mps': 0.05,
                                                       'min_angular_radps': 0.5})
    assert torch.equal(half_scale, weights)   # thresholds are in m/s and rad/s, not normalised units


def test_a_turn_on_the_spot_weight_that_is_not_positive_is_refused(dataset_dir, tmp_path):
    config = tiny_config()
    config['training']['turn_on_the_spot'] = {'linear_weight': 0.0, 'max_linear_mps': 0.05, 'min_angular_radps': 0.5}
    with pytest.raises(ConfigError, match=r'turn_on_the_spot\.linear_weight'):
        train(config, dataset_dir, tmp_path / 'run', epochs=1, progress=False)


def test_a_negative_lpe_pose_jitter_is_refused():
    config = tiny_config()
    config['training']['lpe_pose_jitter'] = {'shift_px': -1.0, 'yaw_deg': 2.0}
    with pytest.raises(ConfigError, match=r'training\.lpe_pose_jitter'):
        load_config(config)


def test_an_lpe_controller_trains_with_its_lpe_images_jittered(bag, tmp_path):
    from intentionnet_controller.checkpoint import read_checkpoint
    from intentionnet_controller.dataset import build_dataset

    jitter = {'shift_px': 2.0, 'yaw_deg': 3.0}
    config = tiny_config('intentionnet_lpe', lpe_pose_jitter=jitter, val_fraction=0.2)
    config['dataset']['topics'] = {'lpe': 'intention/lpe'}
    build_dataset([bag], tmp_path / 'set', config, progress=False)
    summary = train(config, tmp_path / 'set', tmp_path / 'run', epochs=1, progress=False)
    assert summary['epochs_done'] == 1 and torch.isfinite(torch.tensor(summary['best_val_loss']))
    assert read_checkpoint(tmp_path / 'run' / 'last.pt')['training_config']['lpe_pose_jitter'] == jitter


def test_validate_scores_every_frame_and_a_trained_checkpoint_better(dataset_dir, checkpoint, tmp_path, capsys):
    import argparse

    from intentionnet_controller.commands import run_validate
    from intentionnet_controller.dataset import open_dataset
    from intentionnet_controller.training import validate_checkpoint

    torch.manual_seed(0)
    config = tiny_config(**OVERFIT)
    config['model']['dropout'] = 0.0
    train(config, dataset_dir, tmp_path / 'run', epochs=10, progress=False)
    untrained = validate_checkpoint(checkpoint, dataset_dir)
    trained = validate_checkpoint(tmp_path / 'run' / 'last.pt', dataset_dir)
    assert untrained['frames'] == sum(len(s.intention) for s in open_dataset(dataset_dir).sequences)
    assert trained['loss'] < 0.5 * untrained['loss']
    args = argparse.Namespace(checkpoint=[checkpoint, tmp_path / 'missing.pt'], data=[dataset_dir], json=True)
    assert run_validate(args) == 1 and 'missing.pt' in capsys.readouterr().err
