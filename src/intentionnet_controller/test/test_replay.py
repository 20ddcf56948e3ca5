"""`intentionnet replay` on a bag written by the test."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from intentionnet_controller.replay import gain, metrics, replay, run
from intentionnet_controller.synthetic import write_bag


def test_replay_reports_per_intention_and_writes_csv_and_png(bag, checkpoint, tmp_path, capsys):
    args = argparse.Namespace(bag=str(bag), checkpoint=str(checkpoint), config=None, stride=None, json=True, threads=1,
                              csv=tmp_path / 'frames.csv', png=tmp_path / 'plot.png')
    assert run(args) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['frames'] == 135 and result['frame_stride'] == 1  # the checkpoint was "trained" at stride 1
    assert set(result['per_intention']) == {'forward', 'left', 'right'}
    assert result['speed_vs_real_time'] > 0
    assert sum(m['frames'] for m in result['per_intention'].values()) == 135
    assert len((tmp_path / 'frames.csv').read_text().splitlines()) == 136
    assert (tmp_path / 'plot.png').read_bytes()[:4] == b'\x89PNG'


def test_replay_stands_still_on_stop_as_the_controller_node_does(checkpoint, tmp_path):
    bag = write_bag(tmp_path / 'to_goal', seconds=4.0, stop_last_s=1.0)
    result, rows = replay(bag, checkpoint, progress=False)
    stopped = [r for r in rows if r['intention'] == 'stop']
    assert len(stopped) == 15 and len(rows) == 60
    assert all((r['predicted_linear'], r['predicted_angular'], r['override_reason']) == (0.0, 0.0, 'stop')
               for r in stopped)
    assert all(r['override_reason'] == '' for r in rows if r['intention'] != 'stop')
    assert result['per_intention']['stop']['mae_linear_mps'] == 0.0


def test_metrics_are_mae_correlation_and_gain():
    recorded = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, -1.0]])
    m = metrics(recorded, recorded * [2.0, 1.0] + [0.0, 0.5])
    assert m['mae_linear_mps'] == pytest.approx(1.0) and m['mae_angular_radps'] == pytest.approx(0.5)
    assert m['corr_linear'] == pytest.approx(1.0) and m['corr_angular'] == pytest.approx(1.0)
    assert m['gain_linear'] == pytest.approx(2.0) and m['gain_angular'] == pytest.approx(1.0)
    assert metrics(np.ones((3, 2)), recorded)['corr_linear'] is None
    assert metrics(np.ones((3, 2)), recorded)['gain_linear'] is None


def test_gain_shows_a_controller_that_turns_a_third_as_much():
    recorded = np.random.default_rng(0).normal(0.0, 0.5, 500)
    noise = np.random.default_rng(1).normal(0.0, 0.05, 500)
    assert gain(recorded, recorded / 3.0 + 0.1 + noise) == pytest.approx(1 / 3, abs=0.03)


def test_replay_names_a_bad_checkpoint(bag, tmp_path, capsys):
    args = argparse.Namespace(bag=str(bag), checkpoint=str(tmp_path / 'none.pt'), config=None, stride=None, threads=1,
                              json=True, csv=None, png=None)
    assert run(args) == 1
    assert 'none.pt: checkpoint not found' in capsys.readouterr().err
