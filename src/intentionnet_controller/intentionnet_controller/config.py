"""Model, training and dataset configuration: every default lives here, YAML files override them."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from intentionnet_common.config import ConfigError, load_yaml, merge_config

ARCHITECTURES = ('decision', 'intentionnet_dlm', 'intentionnet_lpe')

MODEL_DEFAULTS: dict[str, Any] = {
    'architecture': 'decision',       # decision | intentionnet_dlm | intentionnet_lpe
    'image_size': 112,                # square input side in pixels, at training and run time
    'cameras': ['left', 'center', 'right'],
    'intentions': ['forward', 'left', 'right', 'stop'],
    'stem_widths': [32, 48],          # stride-2 convolutions before the first block
    'block_widths': [48, 96, 192],    # per block: memory (ConvLSTM hidden) and strided-conv channels
    'kernel_size': 3,
    'head_pool': 4,                   # feature maps are average-pooled to head_pool x head_pool per camera
    'head_hidden': 256,
    'lpe_widths': [16, 32, 64, 64],   # intentionnet_lpe: CNN on the LPE image
    'dropout': 0.3,
    'max_linear_mps': 1.0,            # normalised outputs in [-1, 1] are scaled by these
    'max_angular_radps': 1.0,
    'mean': [0.485, 0.456, 0.406],    # ImageNet normalisation
    'std': [0.229, 0.224, 0.225],
}

TRAINING_DEFAULTS: dict[str, Any] = {
    'sequence_length': 35,
    'k1': 5,                          # TBPTT: an update every k1 predictions ...
    'k2': 10,                         # ... backpropagated through the last k2 steps
    'batch_size': 36,
    'base_lr': 1.0e-7,                # LR = base_lr * batch_size * k2 (linear scaling rule)
    'weight_decay': 5.0e-4,
    'epochs': 200,
    'lr_milestones': [70, 140],
    'lr_gamma': 0.1,
    'val_fraction': 0.1,
    'colour_jitter': {'brightness': 0.4, 'contrast': 0.4, 'saturation': 0.4, 'hue': 0.1},
    'mirror_probability': 0.5,
    # intentionnet_lpe: each window's LPE images shifted (each axis, pixels) and turned (degrees) at random about
    # the robot, as drifting odometry moves them (one pixel is 0.31 m at 64 px over 20 m). 0: off, as the shipped
    # lpe_sim.pt was trained; with labels that follow the true route it drove worse (models/lpe_sim.md).
    'lpe_pose_jitter': {'shift_px': 0.0, 'yaw_deg': 0.0},
    'balance': {'enabled': True, 'min_share': 0.2, 'ratio': 1.0},
    'grad_clip': 10.0,
    # The linear error of a label that turns on the spot (no faster than max_linear_mps, at least min_angular_radps)
    # counts linear_weight times: where standing and walking on are both plausible, the net then stands to turn
    # round rather than creep on into the wall. 1: plain squared error, as the shipped models were trained.
    'turn_on_the_spot': {'linear_weight': 1.0, 'max_linear_mps': 0.05, 'min_angular_radps': 0.5},
    'ema_decay': 0.0,                 # 0: the policy is the last update's weights; else their moving average,
                                      # steadier in closed loop than any one update (see the model card)
    'num_workers': 0,
    'seed': 0,
    'max_minutes': 0.0,               # 0: no time limit; otherwise stop (and save) after this long
    'threads': 0,                     # torch threads per process; 0: torch's default
}

DATASET_DEFAULTS: dict[str, Any] = {
    'topics': {
        'left': 'camera/left/image_raw',
        'center': 'camera/center/image_raw',
        'right': 'camera/right/image_raw',
        'cmd_vel': 'cmd_vel',
        'intention': 'intention/dlm',
        'lpe': '',                     # set to intention/lpe to also store LPE images
    },
    'image_size': 112,
    'frame_stride': 3,                 # keep every third synchronised frame
    'sync_slop_s': 0.05,               # cameras farther apart than this are not one frame
    'max_label_delay_s': 0.5,          # the label is the first cmd_vel within this after the frame
    'max_gap_s': 0.5,                  # a longer gap between frames starts a new sequence
    'min_sequence_frames': 10,         # shorter sequences (after the stride) are dropped
    'intentions': ['forward', 'left', 'right', 'stop'],
}

DEFAULTS = {'model': MODEL_DEFAULTS, 'training': TRAINING_DEFAULTS, 'dataset': DATASET_DEFAULTS}


def load_config(source: str | Path | dict[str, Any] | None) -> dict[str, Any]:
    """Defaults overlaid with a YAML file or dict ({model, training, dataset}), checked for sense."""
    if source is None:
        overrides, name = {}, '<defaults>'
    elif isinstance(source, dict):
        overrides, name = source, '<dict>'
    else:
        overrides, name = load_yaml(source), str(source)
    config = merge_config(DEFAULTS, overrides, name)
    _validate(config, name)
    return config


def _validate(config: dict[str, Any], name: str) -> None:
    """Reject combinations that cannot train or run, naming the key."""
    model, training = config['model'], config['training']
    if model['architecture'] not in ARCHITECTURES:
        raise ConfigError(f'{name}: "model.architecture" must be one of {", ".join(ARCHITECTURES)}, '
                          f'got {model["architecture"]!r}')
    if len(model['cameras']) < 1 or len(model['intentions']) < 1:
        raise ConfigError(f'{name}: "model.cameras" and "model.intentions" must not be empty')
    if model['architecture'] == 'decision' and len(model['block_widths']) < 1:
        raise ConfigError(f'{name}: "model.block_widths" needs at least one block')
    if not 0.0 <= model['dropout'] < 1.0:
        raise ConfigError(f'{name}: "model.dropout" must be in [0, 1), got {model["dropout"]}')
    if training['k2'] < training['k1'] or training['k1'] < 1:
        raise ConfigError(f'{name}: TBPTT needs 1 <= "training.k1" <= "training.k2", '
                          f'got k1={training["k1"]}, k2={training["k2"]}')
    if training['sequence_length'] < training['k1']:
        raise ConfigError(f'{name}: "training.sequence_length" must be at least k1')
    if not 0.0 <= training['ema_decay'] < 1.0:
        raise ConfigError(f'{name}: "training.ema_decay" must be in [0, 1), got {training["ema_decay"]}')
    if training['turn_on_the_spot']['linear_weight'] <= 0.0:
        raise ConfigError(f'{name}: "training.turn_on_the_spot.linear_weight" must be positive')
    jitter = training['lpe_pose_jitter']
    if jitter['shift_px'] < 0.0 or jitter['yaw_deg'] < 0.0:
        raise ConfigError(f'{name}: "training.lpe_pose_jitter" needs shift_px and yaw_deg >= 0, got {jitter}')
    if not 0.0 <= training['val_fraction'] < 1.0:
        raise ConfigError(f'{name}: "training.val_fraction" must be in [0, 1)')
    for key in ('left', 'center', 'right', 'cmd_vel', 'intention'):
        if not config['dataset']['topics'][key]:
            raise ConfigError(f'{name}: "dataset.topics.{key}" must name a topic')


def model_config_only(config: dict[str, Any]) -> dict[str, Any]:
    """The model part, merged over defaults (checkpoints store it in full)."""
    return merge_config(MODEL_DEFAULTS, copy.deepcopy(config), '<checkpoint model config>')


def learning_rate(training: dict[str, Any]) -> float:
    """The paper's linear scaling rule: LR = base_lr x batch size x k2."""
    return training['base_lr'] * training['batch_size'] * training['k2']


__all__ = ['DEFAULTS', 'ConfigError', 'learning_rate', 'load_config', 'model_config_only']
