"""`intentionnet dataset build`, `train`, `validate`, `export` and `average`: argument parsing only."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path


def _fail(exc: Exception) -> int:
    """Print a clear one-line error and return the failure exit code."""
    print(f'error: {exc}', file=sys.stderr)
    return 1


def register_dataset(subparsers) -> None:
    """`intentionnet dataset build BAG... --out DIR`."""
    parser = subparsers.add_parser('dataset', help='turn recorded bags into a training set',
                                   description='Build and inspect controller training sets.')
    actions = parser.add_subparsers(dest='dataset_action', metavar='ACTION', required=True)
    build = actions.add_parser(
        'build', help='convert ROS 2 bags (MCAP or sqlite3) into cached, synchronised sequences',
        description='Synchronise the three cameras, the DLM intention and cmd_vel (the label is the first '
                    'command after each frame), keep every n-th frame, split at gaps and cache resized frames '
                    'as .npy memmaps in DIR (written to a temporary folder, renamed when complete).')
    build.add_argument('bags', nargs='+', metavar='BAG', help='bag folders (rosbag2 MCAP or sqlite3)')
    build.add_argument('--out', required=True, metavar='DIR', help='dataset folder to create')
    build.add_argument('--config', metavar='FILE', default=None,
                       help='YAML with a "dataset:" section (topics, image_size, frame_stride, ...); '
                            'default config/controller_dataset.yaml values are the built-in defaults')
    build.add_argument('--force', action='store_true', help='replace DIR if it exists')
    build.add_argument('--json', action='store_true', help='print the summary as JSON')
    build.set_defaults(func=run_dataset)


def run_dataset(args: argparse.Namespace) -> int:
    """Build the dataset and print its summary."""
    from .bags import BagError
    from .config import ConfigError
    from .dataset import DatasetError, build_dataset

    try:
        summary = build_dataset(args.bags, args.out, args.config, force=args.force, progress=not args.json)
    except (BagError, ConfigError, DatasetError, OSError) as exc:
        return _fail(exc)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f'{args.out}: {summary["frames"]} frames in {summary["sequences"]} sequences from {summary["bags"]} bags, '
          f'{summary["hours"]:.3f} h, one frame every {summary["frame_period_s"]:.3f} s')
    total = max(summary['frames'], 1)
    for word, count in summary['intentions'].items():
        print(f'  {word:>8}: {count:7d} ({100.0 * count / total:5.1f} %)')
    for bag, counts in summary['dropped'].items():
        lost = {k: v for k, v in counts.items() if v and k not in ('centre_frames', 'synchronised_frames')}
        print(f'  {bag}: {counts["synchronised_frames"]}/{counts["centre_frames"]} centre frames synchronised'
              + (f' (dropped: {lost})' if lost else ''))
    return 0


def add_train_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of `intentionnet train` (shared with the torchrun entry)."""
    parser.add_argument('--config', required=True, metavar='FILE',
                        help='model/training YAML, e.g. config/models/decision_small.yaml')
    parser.add_argument('--data', required=True, metavar='DIR', help='dataset folder from `intentionnet dataset build`')
    parser.add_argument('--out', required=True, metavar='RUN', help='run folder: last.pt, best.pt, tensorboard/')
    parser.add_argument('--epochs', type=int, default=None, help='override training.epochs')
    parser.add_argument('--max-minutes', type=float, default=None,
                        help='stop (and save) after this many minutes; overrides training.max_minutes')
    parser.add_argument('--resume', action='store_true', help='continue RUN/last.pt')
    parser.add_argument('--init-from', metavar='CKPT', default=None,
                        help='fine-tune: a new run from this checkpoint\'s weights and network (a released '
                             'model such as models/decision_sim.pt); --config gives only the training settings')
    parser.add_argument('--lr', type=float, default=None,
                        help='with --resume or --init-from: train at this learning rate instead of the '
                             'saved schedule\'s or the config\'s')
    parser.add_argument('--dropout', type=float, default=None,
                        help='with --resume or --init-from: train at this dropout rate instead of the '
                             'checkpoint\'s')
    parser.add_argument('--ema-decay', type=float, default=None,
                        help='with --resume or --init-from: from now on save the moving average of the weights '
                             '(this decay per update, e.g. 0.999) as the policy instead of the last update\'s')
    parser.add_argument('--json', action='store_true', help='print the run summary as JSON (no progress bar)')


def register_train(subparsers) -> None:
    """`intentionnet train --config FILE --data DIR --out RUN`."""
    parser = subparsers.add_parser(
        'train', help='train a controller (TBPTT; one CPU or torchrun DDP)',
        description='Train DECISION or an IntentionNet controller. Under torchrun each process trains on a '
                    'shard (DistributedDataParallel, gloo on CPU, NCCL on GPUs); --nproc N starts torchrun '
                    'for you on this machine.')
    add_train_arguments(parser)
    parser.add_argument('--nproc', type=int, default=1, help='processes on this machine (starts torchrun)')
    parser.set_defaults(func=run_train)


def run_train(args: argparse.Namespace) -> int:
    """Train in this process, or hand over to torchrun for several."""
    nproc = getattr(args, 'nproc', 1)
    if nproc > 1 and 'WORLD_SIZE' not in os.environ:
        return _torchrun(args, nproc)
    from .checkpoint import CheckpointError
    from .config import ConfigError
    from .dataset import DatasetError
    from .training import train

    try:
        summary = train(args.config, args.data, args.out, epochs=args.epochs, max_minutes=args.max_minutes,
                        resume=args.resume, progress=not args.json, learning_rate=args.lr,
                        dropout=args.dropout, init_from=args.init_from, ema_decay=args.ema_decay)
    except (CheckpointError, ConfigError, DatasetError, OSError) as exc:
        return _fail(exc)
    if int(os.environ.get('RANK', '0')) != 0:
        return 0
    if args.json:
        print(json.dumps({k: v for k, v in summary.items() if k != 'history'}, indent=2))
    else:
        last = summary['history'][-1] if summary['history'] else {}
        print(f'{summary["epochs_done"]} epochs in {summary["seconds"]:.0f} s ({summary["frames_per_s"]:.0f} frames/s)'
              f'{", stopped by the time limit" if summary["stopped_by_time"] else ""}; '
              f'last epoch: {last}; best: {summary["best"]}')
    return 0


def _torchrun(args: argparse.Namespace, nproc: int) -> int:
    """Re-run this training under torchrun with nproc processes."""
    command = [sys.executable, '-m', 'torch.distributed.run', '--standalone', f'--nproc-per-node={nproc}',
               '-m', 'intentionnet_controller.training', '--config', args.config, '--data', args.data,
               '--out', args.out]
    for flag, value in (('--epochs', args.epochs), ('--max-minutes', args.max_minutes), ('--lr', args.lr),
                        ('--dropout', args.dropout), ('--init-from', args.init_from),
                        ('--ema-decay', args.ema_decay)):
        if value is not None:
            command += [flag, str(value)]
    command += ['--resume'] * args.resume + ['--json'] * args.json
    return subprocess.call(command)


def register_validate(subparsers) -> None:
    """`intentionnet validate --checkpoint CKPT... --data DIR...`."""
    parser = subparsers.add_parser(
        'validate', help='score checkpoints offline on datasets (loss, mean absolute errors)',
        description='Each checkpoint over every frame of each dataset, as training validates (no dropout or '
                    'augmentation): loss and mean absolute errors. Compares recordings of the same episodes, e.g. '
                    'LPE images from the true pose and from odometry (`generate --localisation`).')
    parser.add_argument('--checkpoint', nargs='+', required=True, type=Path, metavar='CKPT')
    parser.add_argument('--data', nargs='+', required=True, type=Path, metavar='DIR', help='dataset folders')
    parser.add_argument('--json', action='store_true', help='print the scores as JSON')
    parser.set_defaults(func=run_validate)


def run_validate(args: argparse.Namespace) -> int:
    """Score every checkpoint on every dataset, then print a table."""
    from .checkpoint import CheckpointError
    from .config import ConfigError
    from .dataset import DatasetError
    from .training import validate_checkpoint

    try:
        scores = [validate_checkpoint(c, d) for c in args.checkpoint for d in args.data]
    except (CheckpointError, ConfigError, DatasetError, OSError) as exc:
        return _fail(exc)
    if args.json:
        print(json.dumps(scores, indent=2))
        return 0
    print(f'{"checkpoint":<40} {"data":<40} {"frames":>8} {"loss":>8} {"|dv| m/s":>9} {"|dw| rad/s":>10}')
    for s in scores:
        print(f'{s["checkpoint"]:<40} {s["data"]:<40} {s["frames"]:>8} {s["loss"]:>8.4f} '
              f'{s["mae_linear_mps"]:>9.3f} {s["mae_angular_radps"]:>10.3f}')
    return 0


def register_export(subparsers) -> None:
    """`intentionnet export --checkpoint FILE --out DIR [--format torchscript|onnx]`."""
    parser = subparsers.add_parser(
        'export', help='export a checkpoint to TorchScript or ONNX for the robot (no Python model code needed)',
        description='Traces one step of the network per intention into DIR/<intention>.ts (TorchScript, for '
                    'libtorch) or DIR/<intention>.onnx (ONNX, for TensorRT or onnxruntime; checked against the '
                    'eager model with onnxruntime). Each takes (images (1, cameras, 3, S, S) normalised, *memories) '
                    'and returns (normalised velocity, *memories); an LPE network takes (images, lpe). '
                    'DIR/export.json lists the files, memory shapes, normalisation and velocity scales.')
    parser.add_argument('--checkpoint', required=True, metavar='FILE')
    parser.add_argument('--out', required=True, metavar='DIR')
    parser.add_argument('--format', choices=('torchscript', 'onnx'), default='torchscript',
                        help='torchscript (default) or onnx')
    parser.add_argument('--json', action='store_true', help='print what was written as JSON')
    parser.set_defaults(func=run_export)


def run_export(args: argparse.Namespace) -> int:
    """Export, then say what was written."""
    from .checkpoint import CheckpointError
    from .export import ExportError, export_model

    try:
        manifest = export_model(args.checkpoint, args.out, args.format)
    except (CheckpointError, ExportError, OSError) as exc:
        return _fail(exc)
    print(json.dumps(manifest, indent=2) if args.json else f'{args.out}: {", ".join(manifest["files"])}')
    return 0


def register_average(subparsers) -> None:
    """`intentionnet average --out FILE CKPT CKPT...`."""
    parser = subparsers.add_parser(
        'average', help='average the weights of checkpoints of one lineage (a model soup)',
        description='Writes the (weighted) mean of the weights of checkpoints that hold the same network and were '
                    'trained from one another (DAgger rounds, continuations), as one policy file without optimiser '
                    'state. The file records each ingredient\'s path, SHA-256 and weight. Evaluate the result '
                    'closed-loop (evaluate-policy) before using it: averaging unrelated runs gives a useless net.')
    parser.add_argument('checkpoints', nargs='+', type=Path, metavar='CKPT', help='two or more checkpoints')
    parser.add_argument('--out', required=True, type=Path, metavar='FILE', help='the averaged checkpoint')
    parser.add_argument('--weights', nargs='+', type=float, default=None, metavar='W',
                        help='one positive weight per checkpoint (default: equal; normalised to sum to 1)')
    parser.add_argument('--json', action='store_true', help='print what was written as JSON')
    parser.set_defaults(func=run_average)


def run_average(args: argparse.Namespace) -> int:
    """Average, check the result loads as a policy, then say what was written."""
    from . import load_policy
    from .averaging import average_checkpoints
    from .checkpoint import CheckpointError

    try:
        record = average_checkpoints(args.checkpoints, args.out, args.weights)
        load_policy(args.out)
    except (CheckpointError, OSError) as exc:
        return _fail(exc)
    if args.json:
        print(json.dumps(record, indent=2))
    else:
        parts = '\n'.join(f'  {i["weight"]:.3f} x {i["path"]}' for i in record['averaged_from'])
        print(f'{args.out}: sha256 {record["sha256"]}, the mean of\n{parts}')
    return 0
