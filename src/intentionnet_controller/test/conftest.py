"""Shared fixtures: tiny configs, a synthetic bag written with rosbags, its dataset, an untrained checkpoint."""

from __future__ import annotations

import pytest
import torch

from intentionnet_controller.checkpoint import checkpoint_dict, save_checkpoint
from intentionnet_controller.config import load_config
from intentionnet_controller.models import build_model
from intentionnet_controller.synthetic import write_bag

torch.set_num_threads(1)

TINY_MODEL = {'image_size': 32, 'stem_widths': [8], 'block_widths': [8, 16, 16], 'head_pool': 1,
              'head_hidden': 32, 'lpe_widths': [8, 16]}


def tiny_config(architecture: str = 'decision', **training) -> dict:
    """A network small enough to train in seconds on one thread."""
    return {'model': {**TINY_MODEL, 'architecture': architecture},
            'training': {'sequence_length': 10, 'batch_size': 4, 'base_lr': 2.5e-5, 'epochs': 1, 'threads': 1,
                         **training},
            'dataset': {'image_size': 32, 'min_sequence_frames': 5}}


@pytest.fixture(scope='session')
def bag(tmp_path_factory):
    """Ten seconds of the scripted drive at 15 Hz with a one-second gap, MCAP."""
    return write_bag(tmp_path_factory.mktemp('bags') / 'drive', seconds=10.0, gap_at_s=5.0, lpe=True)


@pytest.fixture(scope='session')
def dataset_dir(bag, tmp_path_factory):
    """The bag converted with the tiny dataset settings."""
    from intentionnet_controller.dataset import build_dataset

    out = tmp_path_factory.mktemp('data') / 'set'
    build_dataset([bag], out, tiny_config(), progress=False)
    return out


def save_tiny_checkpoint(path, architecture: str = 'decision', **dataset):
    """An untrained tiny network (seed 0) saved as a checkpoint file; `dataset` adds to its dataset record."""
    torch.manual_seed(0)
    cfg = load_config(tiny_config(architecture))['model']
    save_checkpoint(path, checkpoint_dict(build_model(cfg), cfg, dataset={'frame_stride': 1, **dataset}))
    return path


@pytest.fixture(scope='session')
def checkpoint(tmp_path_factory):
    """An untrained tiny DECISION saved as a checkpoint file."""
    return save_tiny_checkpoint(tmp_path_factory.mktemp('ckpt') / 'decision.pt')
