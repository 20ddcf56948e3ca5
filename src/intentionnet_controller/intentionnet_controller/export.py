"""Export for the robot: one traced step per intention, memories passed in and out explicitly, as TorchScript
(libtorch on the Jetson) or ONNX (TensorRT, onnxruntime); an ONNX export is checked against the eager model."""

from __future__ import annotations

import json
import shutil
import tempfile
import warnings
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch
from torch import Tensor, nn

from .checkpoint import model_from_checkpoint

FORMATS = ('torchscript', 'onnx')
SUFFIX = {'torchscript': '.ts', 'onnx': '.onnx'}
ONNX_OPSET = 17           # TensorRT 8.5 (JetPack 5, the Xavier's last) reads up to 17
ONNX_TOLERANCE = 1e-4     # largest difference from the eager model an ONNX export may show


class Step(NamedTuple):
    """One file to write: the traced module, example inputs, and the names of its inputs and outputs."""

    stem: str
    module: nn.Module
    inputs: tuple[Tensor, ...]
    input_names: list[str]
    output_names: list[str]


class ExportError(RuntimeError):
    """An export that does not reproduce its checkpoint."""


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


class LpeStep(nn.Module):
    """One step of an LPE network (no memory to pass); build it in eval mode: torch.onnx.export restores the
    wrapper's mode to the whole tree afterwards."""

    def __init__(self, model: nn.Module):
        super().__init__()
        self.model = model

    def forward(self, images: Tensor, lpe: Tensor) -> Tensor:
        return self.model.step(images, lpe, None, None)[0]


def check_onnx(path: Path, module: nn.Module, inputs: tuple[Tensor, ...]) -> float:
    """The largest difference between onnxruntime and the eager module on these inputs; ExportError past the
    tolerance (an operator the exporter translated wrongly would otherwise reach the robot)."""
    import onnxruntime

    session = onnxruntime.InferenceSession(str(path), providers=['CPUExecutionProvider'])
    feeds = {arg.name: value.numpy() for arg, value in zip(session.get_inputs(), inputs, strict=True)}
    expected = module(*inputs)
    expected = expected if isinstance(expected, tuple) else (expected,)
    error = max(float(np.abs(got - want.numpy()).max())
                for got, want in zip(session.run(None, feeds), expected, strict=True))
    if not error <= ONNX_TOLERANCE:
        raise ExportError(f'{path.name}: onnxruntime differs from the eager model by {error:.3g} '
                          f'(tolerance {ONNX_TOLERANCE})')
    return error


def write_step(step: Step, path: Path, fmt: str) -> float | None:
    """Trace one step into `path`; for ONNX, the difference from the eager model."""
    if fmt == 'torchscript':
        torch.jit.trace(step.module, step.inputs, check_trace=False).save(str(path))
        return None
    # the TorchScript-based exporter: the per-intention rows depend on the data and defeat torch.export
    torch.onnx.export(step.module, step.inputs, str(path), dynamo=False, opset_version=ONNX_OPSET,
                      input_names=step.input_names, output_names=step.output_names)
    return check_onnx(path, step.module, step.inputs)


def step_modules(model: nn.Module, cfg: dict[str, Any]) -> tuple[list[Step], list[list[int]]]:
    """The step files to write, and the memory shapes they pass in and out."""
    size, cams = cfg['image_size'], len(cfg['cameras'])
    images = torch.rand(1, cams, 3, size, size)
    if model.intention_kind == 'lpe':
        lpe = torch.rand(1, 3, size, size)
        return [Step('lpe', LpeStep(model).eval(), (images, lpe), ['images', 'lpe'], ['command'])], []
    state = model.step(images, torch.zeros(1, dtype=torch.long), None, None)[1]
    flat = flatten_state(state) if state is not None else []
    memory_in = [f'memory_in_{i}' for i in range(len(flat))]
    memory_out = [f'memory_out_{i}' for i in range(len(flat))]
    steps = [Step(word, FixedIntentionStep(model, k, len(state or []), len(cfg['intentions'])).eval(),
                  (images, *flat), ['images', *memory_in], ['command', *memory_out])
             for k, word in enumerate(cfg['intentions'])]
    return steps, [list(t.shape) for t in flat]


def export_model(checkpoint: str | Path, out_dir: str | Path, fmt: str = 'torchscript') -> dict[str, Any]:
    """Write OUT/<intention>.ts|.onnx (or OUT/lpe.*) and OUT/export.json, atomically."""
    if fmt not in FORMATS:
        raise ValueError(f'export format must be one of {", ".join(FORMATS)}, got {fmt!r}')
    model, cfg, _payload = model_from_checkpoint(checkpoint)
    model.eval()
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f'.{out_dir.name}.tmp-', dir=out_dir.parent))
    manifest: dict[str, Any] = {'format': fmt, 'architecture': cfg['architecture'], 'image_size': cfg['image_size'],
                                'cameras': cfg['cameras'], 'mean': cfg['mean'], 'std': cfg['std'],
                                'max_linear_mps': cfg['max_linear_mps'],
                                'max_angular_radps': cfg['max_angular_radps'], 'files': []}
    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter('ignore', torch.jit.TracerWarning)
            warnings.simplefilter('ignore', DeprecationWarning)  # TorchScript still loads on the Jetson's torch
            warnings.simplefilter('ignore', FutureWarning)       # the TorchScript-based ONNX exporter is pinned
            steps, manifest['memory_shapes'] = step_modules(model, cfg)
            errors = {}
            for step in steps:
                name = step.stem + SUFFIX[fmt]
                errors[name] = write_step(step, tmp / name, fmt)
                manifest['files'].append(name)
            if fmt == 'onnx':
                manifest.update(opset=ONNX_OPSET, inputs=steps[0].input_names, outputs=steps[0].output_names,
                                max_abs_error=max(errors.values()))
        (tmp / 'export.json').write_text(json.dumps(manifest, indent=2))
        if out_dir.exists():
            shutil.rmtree(out_dir)
        tmp.rename(out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return manifest
