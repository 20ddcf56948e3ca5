#!/usr/bin/env python3
"""Exported step speed: one network step (normalised images and memories in, command and memories out) of a
checkpoint in eager torch (the baseline), its TorchScript export and its ONNX export in onnxruntime, all at one
thread in the same run, with the ratio of each to eager.

Usage: python benchmarks/bench_export.py [--checkpoint models/decision_sim.pt] [--steps 200] [--json]
(run with the workspace sourced, e.g. via `./intentionnet` or `source install/setup.bash`).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import onnxruntime
import torch

from intentionnet_controller.checkpoint import model_from_checkpoint
from intentionnet_controller.export import export_model

ROOT = Path(__file__).resolve().parents[1]


def median_ms(step: Callable[[], object], steps: int) -> float:
    """Median wall time of one call, after a warm-up."""
    for _ in range(10):
        step()
    times = []
    for _ in range(steps):
        started = time.perf_counter()
        step()
        times.append((time.perf_counter() - started) * 1000)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--checkpoint', default=str(ROOT / 'models/decision_sim.pt'), help='a DLM checkpoint')
    parser.add_argument('--steps', type=int, default=200, help='timed steps per runtime')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    args = parser.parse_args()
    torch.set_num_threads(1)
    model, cfg, _ = model_from_checkpoint(args.checkpoint)
    model.eval()
    figures: dict = {'checkpoint': args.checkpoint, 'load_average_before': os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp, torch.no_grad():
        manifests = {fmt: export_model(args.checkpoint, Path(tmp) / fmt, fmt) for fmt in ('torchscript', 'onnx')}
        size, cams = cfg['image_size'], len(cfg['cameras'])
        images = torch.rand(1, cams, 3, size, size)
        memories = [torch.zeros(shape) for shape in manifests['onnx']['memory_shapes']]
        word = torch.tensor([cfg['intentions'].index('forward')])
        state = model.step(images, word, None, None)[1]
        traced = torch.jit.load(str(Path(tmp) / 'torchscript' / 'forward.ts'))
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = options.inter_op_num_threads = 1
        session = onnxruntime.InferenceSession(str(Path(tmp) / 'onnx' / 'forward.onnx'), options,
                                               providers=['CPUExecutionProvider'])
        feeds = dict(zip(manifests['onnx']['inputs'], [images.numpy(), *(m.numpy() for m in memories)], strict=True))
        figures['ms'] = {'eager': median_ms(lambda: model.step(images, word, state, None), args.steps),
                         'torchscript': median_ms(lambda: traced(images, *memories), args.steps),
                         'onnxruntime': median_ms(lambda: session.run(None, feeds), args.steps)}
    figures['ratio_to_eager'] = {k: v / figures['ms']['eager'] for k, v in figures['ms'].items()}
    figures['onnx_max_abs_error'] = manifests['onnx']['max_abs_error']
    figures['load_average_after'] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0
    print(f'{args.checkpoint}, one thread; load average {figures["load_average_before"]:.1f} before, '
          f'{figures["load_average_after"]:.1f} after')
    for runtime, ms in figures['ms'].items():
        print(f'{runtime:>12}: {ms:.2f} ms per step, {figures["ratio_to_eager"][runtime]:.2f}x eager')
    print(f'ONNX export reproduces eager within {np.float32(figures["onnx_max_abs_error"]):.1e}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
