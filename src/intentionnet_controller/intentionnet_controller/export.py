"""TorchScript export for the robot: one traced step per intention, memories passed in and out explicitly."""

from __future__ import annotations

import json
import shutil
import tempfile
import warnings
from pathlib import Path
from typing import Any

import torch
from torch import Tensor, nn

from .checkpoint import model_from_checkpoint


def flatten_state(state: list) -> list[Tensor]:
    """Per block, per intention (h, c) -> one flat list."""
    return [t for block in state for pair in block for t in pair]


def unflatten_state(flat: tuple[Tensor, ...], blocks: int, intentions: int) -> list:
    """The inverse of flatten_state."""
    it = iter(flat)
    return [[(next(it), next(it)) for _ in range(intentions)] for _ in range(blocks)]


class FixedIntentionStep(nn.Module):
    """One step of a DLM network for a fixed intention, state as flat tensors (traceable)."""

    def __init__(self, model: nn.Module, intention: int, blocks: int, intentions: int):
        super().__init__()
        self.model, self.blocks, self.intentions = model, blocks, intentions
        self.register_buffer('intention', torch.tensor([intention]))

    def forward(self, images: Tensor, *flat: Tensor) -> tuple[Tensor, ...]:
        state = unflatten_state(flat, self.blocks, self.intentions) if flat else None
        out, new_state = self.model.step(images, self.intention, state, None)
        return (out, *flatten_state(new_state)) if new_state is not None else (out,)


def export_torchscript(checkpoint: str | Path, out_dir: str | Path) -> dict[str, Any]:
    """Write OUT/<intention>.ts (or OUT/lpe.ts) and OUT/export.json, atomically."""
    model, cfg, _payload = model_from_checkpoint(checkpoint)
    model.eval()
    size, cams = cfg['image_size'], len(cfg['cameras'])
    images = torch.zeros(1, cams, 3, size, size)
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f'.{out_dir.name}.tmp-', dir=out_dir.parent))
    manifest: dict[str, Any] = {'architecture': cfg['architecture'], 'image_size': size, 'cameras': cfg['cameras'],
                                'mean': cfg['mean'], 'std': cfg['std'], 'max_linear_mps': cfg['max_linear_mps'],
                                'max_angular_radps': cfg['max_angular_radps'], 'files': [], 'memory_shapes': []}
    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter('ignore', torch.jit.TracerWarning)
            warnings.simplefilter('ignore', DeprecationWarning)  # TorchScript still loads on the Jetson's torch
            if model.intention_kind == 'lpe':
                traced = torch.jit.trace(lambda x, lpe: model.step(x, lpe, None, None)[0],
                                         (images, torch.zeros(1, 3, size, size)), check_trace=False)
                traced.save(str(tmp / 'lpe.ts'))
                manifest['files'].append('lpe.ts')
            else:
                state = model.step(images, torch.zeros(1, dtype=torch.long), None, None)[1]
                flat = flatten_state(state) if state is not None else []
                manifest['memory_shapes'] = [list(t.shape) for t in flat]
                blocks = len(state) if state is not None else 0
                for k, word in enumerate(cfg['intentions']):
                    step = FixedIntentionStep(model, k, blocks, len(cfg['intentions'])).eval()
                    zeros = tuple(torch.zeros_like(t) for t in flat)
                    torch.jit.trace(step, (images, *zeros), check_trace=False).save(str(tmp / f'{word}.ts'))
                    manifest['files'].append(f'{word}.ts')
        (tmp / 'export.json').write_text(json.dumps(manifest, indent=2))
        if out_dir.exists():
            shutil.rmtree(out_dir)
        tmp.rename(out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return manifest
