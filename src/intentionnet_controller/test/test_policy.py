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


def mirrored(images: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """The scene seen in a mirror: every frame flipped, the left and right cameras swapped."""
    return tuple(np.ascontiguousarray(image[:, ::-1]) for image in images[::-1])


def test_a_mirror_averaged_policy_turns_the_other_way_in_the_mirrored_scene_step_after_step(checkpoint):
    plain, averaged, in_mirror = (load_policy(checkpoint, mirror_average=m) for m in (False, True, True))
    for seed, word, mirror_word in ((5, 'left', 'right'), (6, 'forward', 'forward'), (7, 'left', 'right')):
        linear, angular = averaged.step(frames(seed), word)
        assert in_mirror.step(mirrored(frames(seed)), mirror_word) == pytest.approx((linear, -angular), abs=1e-5)
    plain_linear, plain_angular = plain.step(frames(5), 'left')
    mirror_linear, mirror_angular = load_policy(checkpoint).step(mirrored(frames(5)), 'right')
    averaged.reset()
    assert averaged.step(frames(5), 'left') == pytest.approx(
        ((plain_linear + mirror_linear) / 2, (plain_angular - mirror_angular) / 2), abs=1e-5)


def test_a_mirror_averaged_lpe_policy_flips_the_lpe_image_with_the_cameras(tmp_path):
    cfg = load_config(tiny_config('intentionnet_lpe'))['model']
    path = tmp_path / 'lpe.pt'
    torch.manual_seed(0)
    save_checkpoint(path, checkpoint_dict(build_model(cfg), cfg))
    averaged = load_policy(path, mirror_average=True)
    lpe = frames(9)[0]
    linear, angular = averaged.step(frames(8), lpe)
    assert abs(angular) > 1e-4   # an untrained net turns somewhere: the check below can fail
    assert averaged.step(mirrored(frames(8)), np.ascontiguousarray(lpe[:, ::-1])) == pytest.approx(
        (linear, -angular), abs=1e-5)
