"""Weight averaging of checkpoints trained from one another: a uniform or weighted "model soup" (Wortsman et al.,
ICML 2022). Checkpoints of one lineage sit in one basin, and their average can drive better than any of them."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from intentionnet_common.files import file_sha256

from .checkpoint import CheckpointError, read_checkpoint, save_checkpoint

# What the averaged file keeps from its first ingredient (besides the averaged weights); the rest belongs to one run.
KEPT_KEYS = ('format', 'version', 'architecture', 'model_config', 'normalisation', 'intentions', 'velocity_scale',
             'training_config')
# Must agree between ingredients: the same network, fed the same way.
MATCHING_KEYS = ('architecture', 'model_config', 'normalisation', 'intentions', 'velocity_scale')
MATCHING_DATASET_KEYS = ('frame_stride', 'frame_period_s', 'image_size')


def average_checkpoints(sources: list[Path], target: Path, weights: list[float] | None = None) -> dict[str, Any]:
    """Write target with the (weighted) mean of the sources' weights; returns what it records about them.

    Every source must hold the same network (config, parameter names and shapes) fed the same frames; the first
    mismatch is named. Weights are normalised to sum to 1; integer buffers must be equal and are copied."""
    if len(sources) < 2:
        raise CheckpointError(f'averaging needs at least two checkpoints, got {len(sources)}')
    weights = [1.0] * len(sources) if weights is None else list(weights)
    if len(weights) != len(sources) or any(w <= 0 for w in weights):
        raise CheckpointError(f'{len(weights)} weights for {len(sources)} checkpoints; one positive weight each')
    payloads = [read_checkpoint(path) for path in sources]
    for path, payload in zip(sources[1:], payloads[1:], strict=True):
        _check_compatible(sources[0], payloads[0], path, payload)
    total = sum(weights)
    state = {name: _mean_tensor(name, [p['state_dict'][name] for p in payloads], [w / total for w in weights],
                                sources)
             for name in payloads[0]['state_dict']}
    ingredients = [{'path': str(path), 'sha256': file_sha256(path),
                    'weight': round(w / total, 6)} for path, w in zip(sources, weights, strict=True)]
    averaged = {key: payloads[0][key] for key in KEPT_KEYS if key in payloads[0]}
    averaged.update(state_dict=state, averaged_from=ingredients)
    if 'dataset' in payloads[0]:
        averaged['dataset'] = {key: payloads[0]['dataset'][key] for key in MATCHING_DATASET_KEYS
                               if key in payloads[0]['dataset']}
    save_checkpoint(target, averaged)
    return {'checkpoint': str(target), 'averaged_from': ingredients,
            'sha256': file_sha256(target)}


def _check_compatible(first: Path, reference: dict[str, Any], path: Path, payload: dict[str, Any]) -> None:
    """The same network and inputs as the first ingredient, or a CheckpointError naming the difference."""
    for key in MATCHING_KEYS:
        if payload[key] != reference[key]:
            raise CheckpointError(f'{path}: "{key}" differs from {first} ({payload[key]} vs {reference[key]}); '
                                  'only checkpoints of one network can be averaged')
    for key in MATCHING_DATASET_KEYS:
        mine, theirs = payload.get('dataset', {}).get(key), reference.get('dataset', {}).get(key)
        if mine != theirs:
            raise CheckpointError(f'{path}: dataset "{key}" is {mine}, {first} has {theirs}: trained on other frames')
    names, expected = set(payload['state_dict']), set(reference['state_dict'])
    if names != expected:
        raise CheckpointError(f'{path}: parameters differ from {first}: missing {sorted(expected - names)[:5]}, '
                              f'extra {sorted(names - expected)[:5]}')
    for name, tensor in payload['state_dict'].items():
        if tensor.shape != reference['state_dict'][name].shape:
            raise CheckpointError(f'{path}: "{name}" has shape {tuple(tensor.shape)}, '
                                  f'{first} has {tuple(reference["state_dict"][name].shape)}')


def _mean_tensor(name: str, tensors: list[torch.Tensor], weights: list[float], sources: list[Path]) -> torch.Tensor:
    """Weighted mean of a floating-point tensor; an integer buffer (a counter) must agree and is kept."""
    if tensors[0].is_floating_point():
        return sum(w * t.double() for w, t in zip(weights, tensors, strict=True)).to(tensors[0].dtype)
    for path, tensor in zip(sources[1:], tensors[1:], strict=True):
        if not torch.equal(tensor, tensors[0]):
            raise CheckpointError(f'{path}: integer buffer "{name}" differs from {sources[0]}; cannot average it')
    return tensors[0].clone()
