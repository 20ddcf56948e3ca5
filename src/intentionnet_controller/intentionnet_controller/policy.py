"""Stateful inference: load_policy(path).step(images, intention) -> (linear m/s, angular rad/s)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .augment import mirror_inputs, mirror_table
from .checkpoint import model_from_checkpoint
from .images import resize_rgb


class Policy:
    """A trained controller at run time: dropout off, every intention's memory kept between steps.

    With `mirror_average` each step also runs the mirrored scene (images flipped, left and right cameras and
    intentions swapped, the LPE image flipped: the training's mirror augmentation) and averages the two commands,
    the mirrored one's turn negated. The network was taught both, so their mean is the same behaviour with less
    of either's error; the mirrored copy keeps a memory of its own."""

    def __init__(self, model: torch.nn.Module, model_config: dict[str, Any], metadata: dict[str, Any] | None = None,
                 device: str = 'cpu', mirror_average: bool = False):
        self.model = model.to(device).eval()
        self.config = model_config
        self.metadata = metadata or {}
        self.device = torch.device(device)
        self.intentions = list(model_config['intentions'])
        self.intention_kind = model.intention_kind
        self.image_size = model_config['image_size']
        self.max_linear = float(model_config['max_linear_mps'])
        self.max_angular = float(model_config['max_angular_radps'])
        self._mean = torch.tensor(model_config['mean'], device=self.device).view(3, 1, 1) * 255.0
        self._std = torch.tensor(model_config['std'], device=self.device).view(3, 1, 1) * 255.0
        self.mirror_average = mirror_average
        self._camera_mirror = torch.as_tensor(mirror_table(list(model_config['cameras'])), device=self.device)
        self._intention_mirror = (None if self.intention_kind == 'lpe' else
                                  torch.as_tensor(mirror_table(self.intentions), device=self.device))
        self._state = None

    def reset(self) -> None:
        """Forget every intention's memory (a new run, or after a stop or a stale input)."""
        self._state = None

    def _tensor(self, image: np.ndarray) -> torch.Tensor:
        """HxWx3 uint8 of any size -> normalised 3xSxS float."""
        resized = resize_rgb(np.asarray(image), self.image_size)
        pixels = torch.from_numpy(resized).to(self.device).permute(2, 0, 1).float()
        return (pixels - self._mean) / self._std

    def _intention(self, intention) -> torch.Tensor:
        """The DLM word as an index, or the LPE image as a normalised tensor."""
        if self.intention_kind == 'lpe':
            return self._tensor(intention).unsqueeze(0)
        if intention not in self.intentions:
            raise ValueError(f'unknown intention {intention!r}: this policy knows {", ".join(self.intentions)}')
        return torch.tensor([self.intentions.index(intention)], device=self.device)

    def step(self, images: Sequence[np.ndarray], intention) -> tuple[float, float]:
        """One control step from the (left, center, right) frames and the current intention."""
        if len(images) != len(self.config['cameras']):
            raise ValueError(f'expected {len(self.config["cameras"])} images '
                             f'({", ".join(self.config["cameras"])}), got {len(images)}')
        with torch.inference_mode():
            batch = torch.stack([self._tensor(image) for image in images]).unsqueeze(0)
            steer = self._intention(intention)
            if self.mirror_average:
                batch, steer = self._with_mirror(batch, steer)
            out, self._state = self.model.step(batch, steer, self._state, None)
        linear, angular = out[0].tolist()
        if self.mirror_average:
            linear, angular = (linear + out[1, 0].item()) / 2, (angular - out[1, 1].item()) / 2
        return linear * self.max_linear, angular * self.max_angular

    def _with_mirror(self, batch: torch.Tensor, steer: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The step's inputs (batch of one) followed by their mirror image: a batch of two."""
        mirrored, steer_mirrored = mirror_inputs(batch, steer, self._camera_mirror, self._intention_mirror)
        return torch.cat([batch, mirrored]), torch.cat([steer, steer_mirrored])


def load_policy(path: str | Path, device: str = 'cpu', mirror_average: bool = False) -> Policy:
    """The policy stored in a checkpoint file (CheckpointError with the file name when it cannot be used)."""
    model, model_config, payload = model_from_checkpoint(path)
    metadata = {key: payload[key] for key in ('epoch', 'val_loss', 'dataset') if key in payload}
    return Policy(model, model_config, metadata, device, mirror_average)
