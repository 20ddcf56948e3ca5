"""Averaging checkpoints: the weighted mean of every weight, a file that loads as a policy, clear refusals."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch
from conftest import tiny_config

from intentionnet_controller import load_policy
from intentionnet_controller.averaging import average_checkpoints
from intentionnet_controller.checkpoint import CheckpointError, checkpoint_dict, save_checkpoint
from intentionnet_controller.config import load_config
from intentionnet_controller.models import build_model


def saved(path, seed: int, **model) -> object:
    """An untrained tiny DECISION drawn from `seed` (with optimiser state, as training writes it)."""
    torch.manual_seed(seed)
    cfg = load_config({**tiny_config(), 'model': {**tiny_config()['model'], **model}})['model']
    net = build_model(cfg)
    save_checkpoint(path, checkpoint_dict(net, cfg, dataset={'frame_stride': 1, 'frame_period_s': 0.1},
                                          optimizer={'state': {}}, epoch=3))
    return path


def test_the_average_is_the_weighted_mean_and_drives(tmp_path):
    a, b = saved(tmp_path / 'a.pt', 1), saved(tmp_path / 'b.pt', 2)
    record = average_checkpoints([a, b], tmp_path / 'soup.pt', [3.0, 1.0])
    soup = torch.load(tmp_path / 'soup.pt', weights_only=True)
    first, second = (torch.load(p, weights_only=True)['state_dict'] for p in (a, b))
    for name, value in soup['state_dict'].items():
        assert torch.allclose(value, 0.75 * first[name] + 0.25 * second[name], atol=1e-6), name
    assert [i['weight'] for i in record['averaged_from']] == [0.75, 0.25]
    assert soup['averaged_from'][0]['path'] == str(a) and len(soup['averaged_from'][0]['sha256']) == 64
    assert 'optimizer' not in soup and 'epoch' not in soup   # one run's training state is nobody's
    images = tuple(torch.zeros(32, 32, 3, dtype=torch.uint8).numpy() for _ in range(3))
    assert len(load_policy(tmp_path / 'soup.pt').step(images, 'forward')) == 2


def test_checkpoints_of_other_networks_are_refused_by_name(tmp_path):
    a = saved(tmp_path / 'a.pt', 1)
    wider = saved(tmp_path / 'wider.pt', 2, head_hidden=16)
    with pytest.raises(CheckpointError, match=r'wider\.pt: "model_config" differs'):
        average_checkpoints([a, wider], tmp_path / 'soup.pt')
    with pytest.raises(CheckpointError, match='at least two'):
        average_checkpoints([a], tmp_path / 'soup.pt')
    with pytest.raises(CheckpointError, match='one positive weight each'):
        average_checkpoints([a, saved(tmp_path / 'b.pt', 2)], tmp_path / 'soup.pt', [1.0, 0.0])
    assert not (tmp_path / 'soup.pt').exists()


def test_the_command_line_writes_the_average_or_names_the_missing_file(tmp_path):
    a, b = saved(tmp_path / 'a.pt', 1), saved(tmp_path / 'b.pt', 2)
    command = [sys.executable, '-m', 'intentionnet_bringup.cli', 'average', str(a), str(b), '--out']
    done = subprocess.run([*command, str(tmp_path / 'soup.pt')], capture_output=True, text=True)
    assert done.returncode == 0 and f'0.500 x {a}\n  0.500 x {b}' in done.stdout, done.stderr
    missing = subprocess.run([*command[:-3], str(tmp_path / 'gone.pt'), str(b), '--out', str(tmp_path / 'x.pt')],
                             capture_output=True, text=True)
    assert missing.returncode == 1 and 'gone.pt: checkpoint not found' in missing.stderr
    assert not (tmp_path / 'x.pt').exists()
