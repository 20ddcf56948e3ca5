"""Training sets built from bags: decoded, resized frames cached as .npy memmaps, one folder per sequence.

Layout of DIR: `dataset.json` (format, cameras, intentions, image size, stride, sequences, summary)
and `seq_NNNNN/{images.npy (N, cameras, S, S, 3) uint8, intention.npy (N,) int8,
command.npy (N, 2) float32 (linear m/s, angular rad/s), time_ns.npy (N,) int64[, lpe.npy]}`.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .bags import CAMERAS, BagError, decode_frames, index_bag, split_sequences
from .config import load_config

FORMAT = 'intentionnet-dataset'
VERSION = 1


class DatasetError(ValueError):
    """A dataset folder cannot be used; the message names the folder and the file."""


def build_dataset(bags: list[str | Path], out_dir: str | Path, config: str | Path | dict | None = None,
                  force: bool = False, progress: bool = True) -> dict[str, Any]:
    """Convert bags into DIR atomically (a temp folder renamed at the end); returns the summary."""
    cfg = load_config(config)['dataset']
    out_dir = Path(out_dir)
    if out_dir.exists() and not force:
        raise DatasetError(f'{out_dir}: already exists (use --force to replace it)')
    indexed = [(index_bag(bag, cfg), bag) for bag in bags]  # fail on any bad bag before writing anything
    rule = common_intention_rule(indexed)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f'.{out_dir.name}.tmp-', dir=out_dir.parent))
    tmp.chmod(0o755)
    try:
        sequences, kept = [], Counter()
        for index, bag in indexed:
            runs = split_sequences(index, cfg['frame_stride'], cfg['min_sequence_frames'])
            names = [f'seq_{len(sequences) + i:05d}' for i in range(len(runs))]
            _write_bag_sequences(tmp, bag, runs, names, cfg, progress)
            for name, run in zip(names, runs, strict=True):
                kept.update(frame.intention for frame in run)
                sequences.append({'name': name, 'bag': str(bag), 'frames': len(run),
                                  'start_ns': run[0].time_ns, 'duration_s': (run[-1].time_ns - run[0].time_ns) / 1e9})
        manifest = {**_manifest(cfg, sequences, indexed, kept), 'intention_rule': rule}
        (tmp / 'dataset.json').write_text(json.dumps(manifest, indent=2))
        _replace(tmp, out_dir)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    return manifest['summary']


def common_intention_rule(indexed: list) -> dict[str, Any] | None:
    """The DLM rule every bag was recorded under, None when some bag does not say; bags under two rules are
    refused (a controller would learn two timings of the same word)."""
    first: dict[str, tuple[dict[str, Any], Any]] = {}
    for index, bag in indexed:
        if index.intention_rule is not None:
            first.setdefault(json.dumps(index.intention_rule, sort_keys=True), (index.intention_rule, bag))
    if len(first) > 1:
        (rule_a, bag_a), (rule_b, bag_b) = list(first.values())[:2]
        keys = sorted(k for k in rule_a.keys() | rule_b.keys() if rule_a.get(k) != rule_b.get(k))
        raise DatasetError(f'{bag_a} and {bag_b} were recorded under different intention rules '
                           f'({", ".join(f"{k}: {rule_a.get(k)!r} vs {rule_b.get(k)!r}" for k in keys)}); '
                           'build one dataset per rule')
    if not first or any(index.intention_rule is None for index, _bag in indexed):
        return None
    return next(iter(first.values()))[0]


def _write_bag_sequences(root: Path, bag: str | Path, runs: list[list], names: list[str], cfg: dict[str, Any],
                         progress: bool) -> None:
    """Decode every run of one bag in a single pass, straight into preallocated memmaps."""
    from tqdm import tqdm

    size, slots, targets = cfg['image_size'], [], []
    for name, run in zip(names, runs, strict=True):
        folder = root / name
        folder.mkdir()
        n = len(run)
        images = np.lib.format.open_memmap(folder / 'images.npy', 'w+', np.uint8, (n, len(CAMERAS), size, size, 3))
        lpe = (np.lib.format.open_memmap(folder / 'lpe.npy', 'w+', np.uint8, (n, size, size, 3))
               if 'lpe' in run[0].images else None)
        targets.append((images, lpe))
        slots += [(len(targets) - 1, i) for i in range(n)]
        np.save(folder / 'intention.npy', np.asarray([cfg['intentions'].index(f.intention) for f in run], np.int8))
        np.save(folder / 'command.npy', np.asarray([(f.linear, f.angular) for f in run], np.float32))
        np.save(folder / 'time_ns.npy', np.asarray([f.time_ns for f in run], np.int64))
    frames = [frame for run in runs for frame in run]
    decoded = decode_frames(bag, frames, cfg, size)
    for number, parts in tqdm(decoded, total=len(frames), desc=Path(bag).name, disable=not progress, leave=False):
        target, position = slots[number]
        images, lpe = targets[target]
        images[position] = np.stack([parts[camera] for camera in CAMERAS])
        if lpe is not None:
            lpe[position] = parts['lpe']
    for images, lpe in targets:
        images.flush()
        if lpe is not None:
            lpe.flush()


def _manifest(cfg: dict[str, Any], sequences: list[dict], indexed: list, kept: Counter) -> dict[str, Any]:
    """What the folder holds, and the summary a person reads."""
    histogram: Counter = Counter()
    periods = []
    for index, _bag in indexed:
        histogram.update(f.intention for f in index.frames)
    frames = sum(s['frames'] for s in sequences)
    if frames == 0:
        raise DatasetError('no usable frames in ' + ', '.join(str(b) for _i, b in indexed) + ': ' +
                           '; '.join(f'{Path(b).name}: {i.counts}' for i, b in indexed))
    for s in sequences:
        if s['frames'] > 1:
            periods.append(s['duration_s'] / (s['frames'] - 1))
    summary = {
        'bags': len(indexed),
        'sequences': len(sequences),
        'frames': frames,
        'hours': sum(s['duration_s'] for s in sequences) / 3600.0,
        'frame_period_s': float(np.median(periods)) if periods else 0.0,
        'intentions': {word: kept.get(word, 0) for word in cfg['intentions']},
        'intentions_synchronised': {word: histogram.get(word, 0) for word in cfg['intentions']},
        'dropped': {Path(b).name: i.counts for i, b in indexed},
    }
    return {'format': FORMAT, 'version': VERSION, 'cameras': list(CAMERAS), 'intentions': cfg['intentions'],
            'image_size': cfg['image_size'], 'frame_stride': cfg['frame_stride'],
            'has_lpe': bool(cfg['topics'].get('lpe')), 'config': cfg, 'sequences': sequences, 'summary': summary}


def _replace(tmp: Path, out_dir: Path) -> None:
    """Move the finished folder into place; an old one is removed only after the new one is there."""
    if not out_dir.exists():
        tmp.rename(out_dir)
        return
    old = out_dir.with_name(f'.{out_dir.name}.old-{tmp.name}')
    out_dir.rename(old)
    tmp.rename(out_dir)
    shutil.rmtree(old)


@dataclass
class Sequence:
    """One cached sequence, memory-mapped."""

    name: str
    images: np.ndarray        # (N, cameras, S, S, 3) uint8
    intention: np.ndarray     # (N,) int8, index into the dataset's intentions
    command: np.ndarray       # (N, 2) float32
    lpe: np.ndarray | None    # (N, S, S, 3) uint8


@dataclass
class Dataset:
    """A built dataset folder, opened lazily (memmaps)."""

    root: Path
    manifest: dict[str, Any]
    sequences: list[Sequence]

    @property
    def intentions(self) -> list[str]:
        """The intention vocabulary the indices refer to."""
        return list(self.manifest['intentions'])


def open_dataset(root: str | Path) -> Dataset:
    """Open DIR written by build_dataset; a missing or foreign folder fails naming the file."""
    root = Path(root)
    manifest_path = root / 'dataset.json'
    try:
        manifest = json.loads(manifest_path.read_text())
    except FileNotFoundError as exc:
        raise DatasetError(f'{manifest_path}: not found (build the dataset with `intentionnet dataset build`)') from exc
    except json.JSONDecodeError as exc:
        raise DatasetError(f'{manifest_path}: not valid JSON: {exc}') from exc
    if manifest.get('format') != FORMAT or manifest.get('version') != VERSION:
        raise DatasetError(f'{manifest_path}: not an IntentionNet dataset of version {VERSION}')
    sequences = []
    for entry in manifest['sequences']:
        folder = root / entry['name']
        try:
            lpe = np.load(folder / 'lpe.npy', mmap_mode='r') if manifest['has_lpe'] else None
            sequences.append(Sequence(entry['name'], np.load(folder / 'images.npy', mmap_mode='r'),
                                      np.load(folder / 'intention.npy'), np.load(folder / 'command.npy'), lpe))
        except (OSError, ValueError) as exc:
            raise DatasetError(f'{folder}: cannot read the cached sequence: {exc}') from exc
    return Dataset(root, manifest, sequences)


__all__ = ['BagError', 'Dataset', 'DatasetError', 'build_dataset', 'open_dataset']
