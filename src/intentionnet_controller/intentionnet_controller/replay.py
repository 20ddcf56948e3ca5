"""`intentionnet replay BAG --checkpoint FILE`: the controller over a recording, predicted vs recorded."""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np


def correlation(a: np.ndarray, b: np.ndarray) -> float | None:
    """Pearson r, or None where either side is constant (r is undefined)."""
    if len(a) < 2 or np.std(a) < 1e-9 or np.std(b) < 1e-9:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def gain(recorded: np.ndarray, predicted: np.ndarray) -> float | None:
    """Least-squares slope of predicted on recorded: below 1, the controller averages the recorded command towards
    its mean (an under-fitted imitator turns too little); None where the recording is constant."""
    if len(recorded) < 2 or np.std(recorded) < 1e-9:
        return None
    centred = recorded - recorded.mean()
    return float(np.dot(centred, predicted - predicted.mean()) / np.dot(centred, centred))


def metrics(recorded: np.ndarray, predicted: np.ndarray) -> dict[str, Any]:
    """MAE, correlation and gain of linear and angular velocity over (N, 2) arrays."""
    error = np.abs(recorded - predicted)
    return {'frames': len(recorded),
            'mae_linear_mps': float(error[:, 0].mean()), 'mae_angular_radps': float(error[:, 1].mean()),
            'corr_linear': correlation(recorded[:, 0], predicted[:, 0]),
            'corr_angular': correlation(recorded[:, 1], predicted[:, 1]),
            'gain_linear': gain(recorded[:, 0], predicted[:, 0]),
            'gain_angular': gain(recorded[:, 1], predicted[:, 1])}


def replay(bag: str | Path, checkpoint: str | Path, stride: int | None = None, config: str | Path | None = None,
           progress: bool = True) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Run every synchronised frame of the bag, in order, through the controller node's own logic (so `stop` is a
    standing robot, as on the robot); memories reset at each gap."""
    from tqdm import tqdm

    from .bags import decode_frames, index_bag, split_sequences
    from .config import load_config
    from .controller_core import ControllerCore
    from .policy import load_policy

    policy = load_policy(checkpoint)
    core = ControllerCore(policy, camera_timeout_s=math.inf, intention_timeout_s=0.0)
    dataset_cfg = load_config(config)['dataset']
    if policy.intention_kind == 'lpe' and not dataset_cfg['topics']['lpe']:
        dataset_cfg['topics']['lpe'] = 'intention/lpe'
    dataset_cfg['intentions'] = policy.intentions
    stride = stride or int(policy.metadata.get('dataset', {}).get('frame_stride', dataset_cfg['frame_stride']))
    started = time.perf_counter()
    index = index_bag(bag, dataset_cfg)
    runs = split_sequences(index, stride, 1)
    rows = []
    bar = tqdm(total=sum(len(r) for r in runs), desc=f'replay {Path(bag).name}', disable=not progress, leave=False)
    frames = [frame for run in runs for frame in run]
    run_of = [number for number, run in enumerate(runs) for _ in run]
    for i, parts in decode_frames(bag, frames, dataset_cfg, policy.image_size):
        if i == 0 or run_of[i] != run_of[i - 1]:
            policy.reset()  # a gap: the recording does not continue, neither does the memory
        frame = frames[i]
        stamp_s = frame.time_ns / 1e9
        core.on_intention(parts['lpe'] if policy.intention_kind == 'lpe' else frame.intention, stamp_s)
        command = core.on_frame((parts['left'], parts['center'], parts['right']), stamp_s)
        rows.append({'stamp_s': stamp_s, 'sequence': run_of[i], 'intention': frame.intention,
                     'recorded_linear': frame.linear, 'recorded_angular': frame.angular,
                     'predicted_linear': command.linear, 'predicted_angular': command.angular,
                     'override_reason': command.reason})
        bar.update()
    bar.close()
    wall = time.perf_counter() - started
    return summarise(rows, index.duration_s, wall, str(bag), str(checkpoint), stride), rows


def summarise(rows: list[dict[str, Any]], bag_seconds: float, wall: float, bag: str, checkpoint: str,
              stride: int) -> dict[str, Any]:
    """Per-intention and overall metrics, and the speed against real time."""
    result = {'bag': bag, 'checkpoint': checkpoint, 'frames': len(rows), 'frame_stride': stride,
              'bag_seconds': bag_seconds, 'wall_seconds': wall,
              'speed_vs_real_time': bag_seconds / wall if wall > 0 else None, 'per_intention': {}, 'overall': None}
    if not rows:
        return result
    recorded = np.asarray([(r['recorded_linear'], r['recorded_angular']) for r in rows])
    predicted = np.asarray([(r['predicted_linear'], r['predicted_angular']) for r in rows])
    words = np.asarray([r['intention'] for r in rows])
    result['overall'] = metrics(recorded, predicted)
    for word in sorted(set(words)):
        result['per_intention'][word] = metrics(recorded[words == word], predicted[words == word])
    return result


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    """One line per replayed frame."""
    with path.open('w', newline='') as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]) if rows else ['stamp_s'])
        writer.writeheader()
        writer.writerows(rows)


def plot(rows: list[dict[str, Any]], result: dict[str, Any], path: Path) -> None:
    """Recorded and predicted velocities over the bag's time, shaded by intention."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    stamps = np.asarray([r['stamp_s'] for r in rows])
    t = stamps - stamps[0] if len(stamps) else stamps
    colours = {'left': '#cfe3ff', 'right': '#ffd9cc', 'stop': '#e0e0e0', 'forward': '#ffffff'}
    fig, axes = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    sequence = np.asarray([r['sequence'] for r in rows])
    overall = result['overall'] or {}
    for ax, key, unit, mae in ((axes[0], 'linear', 'm/s', 'mae_linear_mps'),
                               (axes[1], 'angular', 'rad/s', 'mae_angular_radps')):
        for i in range(len(rows) - 1):
            if sequence[i] == sequence[i + 1]:
                ax.axvspan(t[i], t[i + 1], color=colours.get(rows[i]['intention'], '#f5f5f5'), lw=0)
        for number in np.unique(sequence):  # separate lines: a gap in the recording is not interpolated
            part = np.flatnonzero(sequence == number)
            first = number == sequence[0]
            ax.plot(t[part], [rows[i][f'recorded_{key}'] for i in part], color='black', lw=1.2,
                    label='recorded' if first else None)
            ax.plot(t[part], [rows[i][f'predicted_{key}'] for i in part], color='tab:orange', lw=1.2,
                    label='predicted' if first else None)
        r = overall.get(f'corr_{key}')
        ax.set_ylabel(f'{key} ({unit})')
        ax.set_title(f'{key}: MAE {overall.get(mae, 0.0):.3f} {unit}, r = {"n/a" if r is None else f"{r:.2f}"}',
                     fontsize=9)
        ax.legend(loc='upper right', fontsize=8)
    axes[1].set_xlabel('bag time (s); background: intention (blue left, red right, grey stop)')
    fig.suptitle(f'{Path(result["bag"]).name} replayed with {Path(result["checkpoint"]).name}')
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def register(subparsers) -> None:
    """`intentionnet replay`."""
    parser = subparsers.add_parser(
        'replay', help='run a controller over a recorded bag and compare with the recorded commands',
        description='Steps the policy over every synchronised frame of BAG in order (memories reset at gaps) '
                    'as fast as the CPU allows; reports MAE and correlation per intention and the speed '
                    'relative to real time.')
    parser.add_argument('bag', metavar='BAG', help='rosbag2 folder (MCAP or sqlite3)')
    parser.add_argument('--checkpoint', required=True, metavar='FILE', help='controller checkpoint (.pt)')
    parser.add_argument('--config', metavar='FILE', help='YAML with a "dataset:" section (topic names, sync)')
    parser.add_argument('--stride', type=int, default=None,
                        help='use every n-th frame (default: the stride the checkpoint was trained with)')
    parser.add_argument('--threads', type=int, default=1,
                        help='torch threads (1 is fastest on a shared CPU; 0: torch default)')
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    parser.add_argument('--csv', metavar='F', type=Path, help='write one row per frame')
    parser.add_argument('--png', metavar='F', type=Path, help='plot recorded vs predicted velocities')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Replay, then print and write what was asked."""
    from .bags import BagError
    from .checkpoint import CheckpointError
    from .config import ConfigError

    if args.threads:
        import torch

        torch.set_num_threads(args.threads)
    try:
        result, rows = replay(args.bag, args.checkpoint, args.stride, args.config, progress=not args.json)
    except (BagError, CheckpointError, ConfigError, OSError, ValueError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 1
    if args.csv:
        write_csv(rows, args.csv)
    if args.png and rows:
        plot(rows, result, args.png)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f'{result["frames"]} frames of {result["bag_seconds"]:.1f} s replayed in {result["wall_seconds"]:.1f} s '
          f'({result["speed_vs_real_time"]:.1f}x real time), stride {result["frame_stride"]}')
    for word, m in {**result['per_intention'], 'all': result['overall'] or {}}.items():
        if m:
            print(f'  {word:>8}: {m["frames"]:6d} frames  MAE {m["mae_linear_mps"]:.3f} m/s '
                  f'{m["mae_angular_radps"]:.3f} rad/s  r {_r(m["corr_linear"])} / {_r(m["corr_angular"])}  '
                  f'gain {_r(m["gain_linear"])} / {_r(m["gain_angular"])}')
    return 0


def _r(value: float | None) -> str:
    """A correlation or gain for people: two decimals, n/a where undefined."""
    return 'n/a' if value is None else f'{value:.2f}'
