#!/usr/bin/env python3
"""Controller speed: load_policy(...).step latency (paper-size and small DECISION) against the FLOP floor
measured in the same run, training frames per second (and the share of a batch's time that its colour jitter
takes), and replay speed against real time.

Usage: python benchmarks/bench_controller.py [--threads 1 2] [--steps 40] [--json]
Latency is measured for each thread count; on a shared, loaded CPU one thread is far faster than two
(the load average is printed with the figures).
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
from pathlib import Path

import numpy as np
import torch

from intentionnet_controller import load_policy
from intentionnet_controller.augment import colour_jitter
from intentionnet_controller.checkpoint import checkpoint_dict, save_checkpoint
from intentionnet_controller.config import load_config
from intentionnet_controller.dataset import build_dataset
from intentionnet_controller.models import build_model, count_flops
from intentionnet_controller.replay import replay
from intentionnet_controller.synthetic import write_bag
from intentionnet_controller.training import train

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {'paper': ROOT / 'config/models/decision_paper.yaml', 'small': ROOT / 'config/models/decision_small.yaml'}


def matmul_gflops(size: int = 2048, repeats: int = 10) -> float:
    """The machine's fp32 matmul rate with the current thread count (the baseline)."""
    a, b = torch.randn(size, size), torch.randn(size, size)
    torch.mm(a, b)
    started = time.perf_counter()
    for _ in range(repeats):
        torch.mm(a, b)
    return 2 * size ** 3 * repeats / (time.perf_counter() - started) / 1e9


def step_latency(config: Path, folder: Path, steps: int, camera_size: tuple[int, int] | None) -> dict:
    """Median ms per Policy.step with random weights; camera_size None feeds frames at the model's size."""
    cfg = load_config(config)['model']
    model = build_model(cfg)
    path = folder / f'{config.stem}.pt'
    save_checkpoint(path, checkpoint_dict(model, cfg))
    policy = load_policy(path)
    size = camera_size or (cfg['image_size'], cfg['image_size'])
    rng = np.random.default_rng(0)
    frames = [tuple(rng.integers(0, 256, (*size, 3), dtype=np.uint8) for _ in range(3)) for _ in range(4)]
    for i in range(5):
        policy.step(frames[i % 4], 'forward')
    times = []
    for i in range(steps):
        started = time.perf_counter()
        policy.step(frames[i % 4], ('forward', 'left', 'right')[i // 10 % 3])
        times.append((time.perf_counter() - started) * 1000)
    return {'ms_median': statistics.median(times), 'ms_p90': float(np.percentile(times, 90)),
            'gflop': count_flops(model, cfg) / 1e9, 'params_m': sum(p.numel() for p in model.parameters()) / 1e6}


def training_and_replay(folder: Path, seconds: float) -> dict:
    """Train the small config for a short time on a synthetic 64x64 drive, then replay its bag."""
    bag = write_bag(folder / 'bench_bag', seconds=60.0, rate_hz=15.0, size=64)
    small = load_config(CONFIGS['small'])
    small['dataset']['image_size'] = 64
    build_dataset([bag], folder / 'data', small, progress=False)
    summary = train(CONFIGS['small'], folder / 'data', folder / 'run', max_minutes=seconds / 60.0, progress=False)
    result, _rows = replay(bag, folder / 'run' / 'last.pt', stride=1, progress=False)
    return {'train_frames_per_s': summary['frames_per_s'], 'train_seconds': summary['seconds'],
            'replay_frames': result['frames'], 'replay_speed_vs_real_time': result['speed_vs_real_time'],
            'replay_frames_per_s': result['frames'] / result['wall_seconds']}


def jitter_ms(cfg: dict, repeats: int = 3) -> float:
    """Median ms of colour jitter on one training batch (batch x sequence x cameras x 3 x size x size)."""
    training, size = cfg['training'], cfg['model']['image_size']
    images = torch.rand(training['batch_size'], training['sequence_length'], len(cfg['model']['cameras']), 3, size,
                        size)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        colour_jitter(images, training['colour_jitter'])
        times.append((time.perf_counter() - started) * 1000)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--threads', type=int, nargs='+', default=[1, 2], help='torch thread counts to time')
    parser.add_argument('--steps', type=int, default=40, help='timed policy steps per configuration')
    parser.add_argument('--train-seconds', type=float, default=30.0, help='length of the training measurement')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    args = parser.parse_args()
    figures: dict = {'load_average_before': os.getloadavg()[0], 'latency': {}}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for threads in args.threads:
            torch.set_num_threads(threads)
            rate = matmul_gflops()
            for name, config in CONFIGS.items():
                latency = step_latency(config, folder, args.steps, None)
                latency['matmul_gflops'] = rate
                latency['floor_ms'] = latency['gflop'] / rate * 1000
                latency['ratio_to_floor'] = latency['ms_median'] / latency['floor_ms']
                latency['ms_median_from_640x480'] = step_latency(config, folder, args.steps // 2,
                                                                 (480, 640))['ms_median']
                figures['latency'][f'{name}_{threads}t'] = latency
        torch.set_num_threads(1)
        figures.update(training_and_replay(folder, args.train_seconds))
        small = load_config(CONFIGS['small'])
        figures['jitter_ms_per_batch'] = jitter_ms(small)
        batch_ms = small['training']['batch_size'] * small['training']['sequence_length'] \
            / figures['train_frames_per_s'] * 1000
        figures['jitter_share_of_batch'] = figures['jitter_ms_per_batch'] / batch_ms
    figures['load_average_after'] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0
    print(f'load average (1 min): {figures["load_average_before"]:.1f} before, '
          f'{figures["load_average_after"]:.1f} after')
    for key, f in figures['latency'].items():
        print(f'{key:>9} DECISION step: {f["ms_median"]:.2f} ms median (p90 {f["ms_p90"]:.2f}), '
              f'{f["ms_median_from_640x480"]:.2f} ms from 640x480 frames; {f["gflop"]:.2f} GFLOP at '
              f'{f["matmul_gflops"]:.0f} GFLOP/s matmul: floor {f["floor_ms"]:.2f} ms, '
              f'ratio {f["ratio_to_floor"]:.2f}x')
    print(f'training (small, TBPTT, 1 thread): {figures["train_frames_per_s"]:.0f} frames/s; colour jitter '
          f'{figures["jitter_ms_per_batch"]:.0f} ms per batch, {figures["jitter_share_of_batch"]:.1%} of its time')
    print(f'replay (small, 1 thread): {figures["replay_frames_per_s"]:.0f} frames/s, '
          f'{figures["replay_speed_vs_real_time"]:.1f}x real time')
    return 0


if __name__ == '__main__':
    sys.exit(main())
