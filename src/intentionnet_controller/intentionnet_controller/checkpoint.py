"""One-file checkpoints: weights, model config, normalisation, intention vocabulary, velocity scales."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import torch
from torch import nn

from .config import ConfigError, model_config_only
from .models import build_model

FORMAT = 'intentionnet-controller'
VERSION = 1


class CheckpointError(ValueError):
    """A checkpoint cannot be used; the message names the file and what is wrong."""


TRAINING_ONLY_KEYS = ('optimizer', 'scheduler', 'training_state_dict')   # a run's last.pt has them, a release not


def resumable(payload: dict[str, Any]) -> bool:
    """Whether a checkpoint is a run's training state (optimiser and schedule), not a released model."""
    return 'optimizer' in payload


def checkpoint_dict(model: nn.Module, model_config: dict[str, Any], **extra: Any) -> dict[str, Any]:
    """Everything a policy needs, in types torch.load(weights_only=True) accepts."""
    return {
        'format': FORMAT,
        'version': VERSION,
        'architecture': model_config['architecture'],
        'model_config': model_config,
        'state_dict': {k: v.detach().cpu() for k, v in model.state_dict().items()},
        'normalisation': {'mean': list(model_config['mean']), 'std': list(model_config['std'])},
        'intentions': list(model_config['intentions']),
        'velocity_scale': {'linear_mps': model_config['max_linear_mps'],
                           'angular_radps': model_config['max_angular_radps']},
        **extra,
    }


def save_checkpoint(path: str | Path, payload: dict[str, Any]) -> None:
    """Write atomically: a crash leaves the previous file, never half of a new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f'.{path.name}.', dir=path.parent)
    os.close(fd)
    try:
        torch.save(payload, tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """Load and check the container; every failure names the file."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f'{path}: checkpoint not found')
    try:
        payload = torch.load(path, map_location='cpu', weights_only=True)
    except Exception as exc:  # torch raises many types for truncated or foreign files
        raise CheckpointError(f'{path}: not a readable checkpoint (truncated or not a torch file): '
                              f'{type(exc).__name__}: {exc}') from exc
    if not isinstance(payload, dict) or payload.get('format') != FORMAT:
        raise CheckpointError(f'{path}: not an IntentionNet controller checkpoint (no "format: {FORMAT}" entry)')
    if payload.get('version') != VERSION:
        raise CheckpointError(f'{path}: checkpoint version {payload.get("version")} is not supported '
                              f'(this code reads version {VERSION})')
    for key in ('model_config', 'state_dict', 'intentions', 'normalisation', 'velocity_scale'):
        if key not in payload:
            raise CheckpointError(f'{path}: checkpoint lacks "{key}"')
    return payload


def trained_intention_rule(path: str | Path) -> dict[str, Any] | None:
    """The DLM rule the checkpoint's training bags were recorded under (None: they did not say)."""
    return read_checkpoint(path).get('dataset', {}).get('intention_rule')


def model_from_checkpoint(path: str | Path) -> tuple[nn.Module, dict[str, Any], dict[str, Any]]:
    """Rebuild the network the checkpoint describes and load its weights (strictly)."""
    payload = read_checkpoint(path)
    try:
        model_config = model_config_only(payload['model_config'])
    except ConfigError as exc:
        raise CheckpointError(f'{path}: its model configuration is not understood: {exc}') from exc
    model = build_model(model_config)
    try:
        model.load_state_dict(payload['state_dict'], strict=True)
    except RuntimeError as exc:
        first = str(exc).splitlines()[1:3]
        raise CheckpointError(f'{path}: weights do not fit a {model_config["architecture"]} network of its '
                              f'configuration (another architecture or a changed one): {" ".join(first)}') from exc
    return model, model_config, payload
