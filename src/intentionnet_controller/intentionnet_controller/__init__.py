"""DECISION and IntentionNet learned controllers: datasets, training, inference, node, replay."""

from __future__ import annotations


def load_policy(path, device: str = 'cpu', mirror_average: bool = False):
    """The policy of a checkpoint: `reset()`, `step((left, center, right), intention) -> (v, w)`."""
    from .policy import load_policy as load  # torch is imported only when a policy is wanted

    return load(path, device, mirror_average)


def train(config, data_dir, out_dir, **overrides):
    """Train a controller (see intentionnet_controller.training.train); returns the run summary."""
    from .training import train as run_training

    return run_training(config, data_dir, out_dir, **overrides)


def build_dataset(bags, out_dir, config=None, **options):
    """Turn bags into a training set (see intentionnet_controller.dataset.build_dataset)."""
    from .dataset import build_dataset as build

    return build(bags, out_dir, config, **options)


__all__ = ['build_dataset', 'load_policy', 'train']
