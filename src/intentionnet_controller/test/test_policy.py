"""Checkpoint round trip, bad checkpoints, and the stateful policy (memories, reset, dropout off, any size)."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from conftest import tiny_config

from intentionnet_controller import load_policy
from intentionnet_controller.checkpoint import CheckpointError, checkpoint_dict, model_from_checkpoint, save_checkpoint
from intentionnet_controller.config import load_config
from intentionnet_controller.models import build_model


def frames(seed: int, size=(48, 64)) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    return tuple(rng.integers(0, 256, (*size, 3), dtype=np.uint8) for _ in range(3))


def test_checkpoint_round_trip_loads_with_weights_only(checkpoint):
    payload = torch.load(checkpoint, weights_only=True)
    assert payload['intentions'] == ['forward', 'left', 'right', 'stop']
    assert payload['normalisation']['mean'] == [0.485, 0.456, 0.406]
    assert payload['velocity_scale'] == {'linear_mps': 1.0, 'angular_radps': 1.0}
    model, cfg, _ = model_from_checkpoint(checkpoint)
    original = build_model(cfg)
    original.load_state_dict(payload['state_dict'])
    for (name, a), (_, b) in zip(model.state_dict().items(), original.state_dict().items(), strict=True):
        assert torch.equal(a, b), name


def test_bad_checkpoints_fail_with_the_file_name(tmp_path, checkpoint):
    with pytest.raises(CheckpointError, match='not found'):
        load_policy(tmp_path / 'missing.pt')
    truncated = tmp_path / 'truncated.pt'
    truncated.write_bytes(checkpoint.read_bytes()[:1000])
    with pytest.raises(CheckpointError, match=r'truncated\.pt: not a readable checkpoint'):
        load_policy(truncated)
    foreign = tmp_path / 'foreign.pt'
    torch.save({'weights': torch.zeros(3)}, foreign)
    with pytest.raises(CheckpointError, match=r'foreign\.pt: not an IntentionNet controller checkpoint'):
        load_policy(foreign)
    other = tmp_path / 'other.pt'
    payload = torch.load(checkpoint, weights_only=True)
    payload['model_config']['architecture'] = 'intentionnet_dlm'
    torch.save(payload, other)
    with pytest.raises(CheckpointError, match=r'other\.pt: weights do not fit a intentionnet_dlm network'):
        load_policy(other)


def test_policy_keeps_memories_resets_and_runs_without_dropout(checkpoint):
    policy = load_policy(checkpoint)
    first = policy.step(frames(0), 'left')
    second = policy.step(frames(0), 'left')
    assert first != second  # the memory moved on
    policy.reset()
    assert policy.step(frames(0), 'left') == pytest.approx(first, abs=1e-6)  # deterministic: dropout off
    policy.reset()
    policy.step(frames(0), 'left')
    policy.step(frames(1), 'forward')  # another intention's memory does not disturb left's
    assert policy.step(frames(0), 'left') == pytest.approx(second, abs=1e-6)


def test_policy_accepts_any_image_size_and_rejects_unknown_words(checkpoint):
    policy = load_policy(checkpoint)
    linear, angular = policy.step(frames(2, size=(480, 640)), 'forward')
    assert np.isfinite([linear, angular]).all() and abs(linear) <= 1.0
    with pytest.raises(ValueError, match='unknown intention'):
        policy.step(frames(2), 'backwards')


def test_lpe_policy_takes_an_image_as_intention(tmp_path):
    cfg = load_config(tiny_config('intentionnet_lpe'))['model']
    path = tmp_path / 'lpe.pt'
    save_checkpoint(path, checkpoint_dict(build_model(cfg), cfg))
    policy = load_policy(path)
    assert policy.intention_kind == 'lpe'
    assert np.isfinite(policy.step(frames(3), frames(4)[0])).all()
