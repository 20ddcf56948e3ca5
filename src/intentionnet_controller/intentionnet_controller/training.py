"""Training with truncated backpropagation through time, on one CPU or under torchrun (DDP) on many GPUs.

`train(config, data_dir, out_dir)` is the library entry (DAgger calls it); `intentionnet train` and
`python -m intentionnet_controller.training` (what torchrun starts) are its command lines.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812 - the usual name
from torch import Tensor, nn
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn

from intentionnet_common.files import file_sha256

from .augment import balanced_selection, colour_jitter, lpe_pose_jitter, mirror, mirror_table, window_classes
from .checkpoint import CheckpointError, checkpoint_dict, read_checkpoint, resumable, save_checkpoint
from .config import ConfigError, learning_rate, load_config, model_config_only
from .dataset import Dataset, DatasetError, open_dataset
from .models import build_model


@dataclass(frozen=True)
class Segment:
    """A contiguous frame range of one sequence, wholly in the training or the validation set."""

    sequence: int
    start: int
    stop: int


@dataclass
class Distributed:
    """This process's place in a torchrun job (rank 0 of 1 without torchrun)."""

    rank: int = 0
    world: int = 1
    local_rank: int = 0

    @property
    def main(self) -> bool:
        """Rank 0 writes logs and checkpoints."""
        return self.rank == 0


def split_segments(dataset: Dataset, val_fraction: float, seed: int) -> tuple[list[Segment], list[Segment]]:
    """Hold out whole sequences when there are enough, else the tail of every sequence."""
    lengths = [len(s.intention) for s in dataset.sequences]
    if val_fraction == 0:
        return [Segment(i, 0, n) for i, n in enumerate(lengths)], []
    if len(lengths) >= math.ceil(1 / val_fraction) * 2:
        order = np.random.default_rng(seed).permutation(len(lengths))
        target, held, val = val_fraction * sum(lengths), 0, set()
        for i in order:
            if held >= target:
                break
            val.add(int(i))
            held += lengths[i]
        return ([Segment(i, 0, n) for i, n in enumerate(lengths) if i not in val],
                [Segment(i, 0, lengths[i]) for i in sorted(val)])
    train, val = [], []
    for i, n in enumerate(lengths):
        cut = n - max(1, round(n * val_fraction))
        train.append(Segment(i, 0, cut))
        val.append(Segment(i, cut, n))
    return train, val


def windows_of(segments: list[Segment], length: int, rng: np.random.Generator | None) -> list[tuple[int, int]]:
    """Non-overlapping windows of `length` frames, at a random offset per segment when rng is given."""
    windows = []
    for seg in segments:
        span = seg.stop - seg.start
        if span < length:
            continue
        offset = int(rng.integers(0, span - length + 1)) % length if rng is not None else 0
        windows += [(seg.sequence, start) for start in range(seg.start + offset, seg.stop - length + 1, length)]
    return windows


def validation_windows(segments: list[Segment], length: int, shortest: int) -> dict[int, list[tuple[int, int]]]:
    """Held-out windows by length: full-length ones, and a whole segment shorter than that (if >= shortest)."""
    by_length: dict[int, list[tuple[int, int]]] = {length: windows_of(segments, length, None)}
    for seg in segments:
        span = seg.stop - seg.start
        if shortest <= span < length:
            by_length.setdefault(span, []).append((seg.sequence, seg.start))
    return by_length


class WindowSet(torch.utils.data.Dataset):
    """Windows of a dataset read from the memmaps (worker processes may read them in parallel)."""

    def __init__(self, dataset: Dataset, windows: list[tuple[int, int]], length: int, intention_map: np.ndarray):
        self.dataset, self.windows, self.length, self.intention_map = dataset, windows, length, intention_map

    def __len__(self) -> int:
        return len(self.windows)

    def __getitem__(self, item: int) -> dict[str, np.ndarray]:
        sequence, start = self.windows[item]
        seq, frames = self.dataset.sequences[sequence], slice(start, start + self.length)
        sample = {'images': np.array(seq.images[frames]),
                  'intention': self.intention_map[seq.intention[frames].astype(np.int64)],
                  'command': np.array(seq.command[frames])}
        if seq.lpe is not None:
            sample['lpe'] = np.array(seq.lpe[frames])
        return sample


def error_weights(target: Tensor, scale: Tensor, spot: dict[str, float]) -> Tensor:
    """Weights of the squared errors of normalised targets: a turn on the spot's linear error counts
    spot['linear_weight'] times (config `training.turn_on_the_spot`)."""
    speed, turn = (target * scale).abs().unbind(-1)
    on_the_spot = (speed <= spot['max_linear_mps']) & (turn >= spot['min_angular_radps'])
    weights = torch.ones_like(target)
    weights[..., 0] = torch.where(on_the_spot, spot['linear_weight'], 1.0)
    return weights


class Trainer:
    """One training run: data, model, optimiser, TBPTT updates, validation, checkpoints and logs."""

    def __init__(self, config: dict[str, Any], dataset: Dataset, out_dir: Path, dist: Distributed,
                 device: torch.device, progress: bool):
        self.config, self.dataset, self.out_dir, self.dist = config, dataset, out_dir, dist
        self.device, self.progress = device, progress
        self.model_cfg, self.train_cfg = config['model'], config['training']
        self.intentions = self.model_cfg['intentions']
        self.lpe = self.model_cfg['architecture'] == 'intentionnet_lpe'
        self._check_dataset()
        self.intention_map = np.asarray([self.intentions.index(w) for w in dataset.intentions], dtype=np.int64)
        self.camera_table = mirror_table(self.model_cfg['cameras'])
        self.intention_table = None if self.lpe else mirror_table(self.intentions)
        self.model = build_model(self.model_cfg).to(device)
        self.net: nn.Module = self.model
        if dist.world > 1:
            self.net = nn.parallel.DistributedDataParallel(
                self.model, device_ids=[device.index] if device.type == 'cuda' else None,
                find_unused_parameters=True)  # only the routed intention's memory and head are used
        decay = self.train_cfg['ema_decay']
        self.average = AveragedModel(self.model, multi_avg_fn=get_ema_multi_avg_fn(decay)) if decay else None
        self.policy: nn.Module = self.average.module if self.average else self.model   # what is saved and driven
        self.optimizer = torch.optim.AdamW(self.model.parameters(), lr=learning_rate(self.train_cfg),
                                           weight_decay=self.train_cfg['weight_decay'])
        self.scheduler = torch.optim.lr_scheduler.MultiStepLR(
            self.optimizer, milestones=self.train_cfg['lr_milestones'], gamma=self.train_cfg['lr_gamma'])
        self.scale = torch.tensor([self.model_cfg['max_linear_mps'], self.model_cfg['max_angular_radps']],
                                  device=device)
        self.mean = torch.tensor(self.model_cfg['mean'], device=device).view(3, 1, 1)
        self.std = torch.tensor(self.model_cfg['std'], device=device).view(3, 1, 1)
        self.train_segments, self.val_segments = split_segments(dataset, self.train_cfg['val_fraction'],
                                                                self.train_cfg['seed'])
        self.epoch, self.global_step, self.best_val = 0, 0, math.inf
        self.initialised_from: dict[str, str] | None = None
        self.writer = None

    def _check_dataset(self) -> None:
        """The dataset must have what the model reads."""
        where = f'{self.dataset.root}/dataset.json'
        unknown = [w for w in self.dataset.intentions if w not in self.intentions]
        if unknown:
            raise DatasetError(f'{where}: intentions {unknown} are not in model.intentions {self.intentions}')
        if len(self.dataset.manifest['cameras']) != len(self.model_cfg['cameras']):
            raise DatasetError(f'{where}: {len(self.dataset.manifest["cameras"])} cameras, '
                               f'the model expects {len(self.model_cfg["cameras"])}')
        if self.lpe and not self.dataset.manifest['has_lpe']:
            raise DatasetError(f'{where}: an intentionnet_lpe model needs LPE images (set dataset.topics.lpe)')

    def _images(self, uint8: Tensor) -> Tensor:
        """(..., S, S, 3) uint8 -> (..., 3, size, size) in [0, 1], resized if the dataset's size differs."""
        x = uint8.to(self.device, non_blocking=True).movedim(-1, -3).float() / 255.0
        size = self.model_cfg['image_size']
        if x.shape[-1] != size:
            lead = x.shape[:-3]
            x = F.interpolate(x.flatten(0, -4), size=(size, size), mode='bilinear', antialias=True,
                              align_corners=False).reshape(*lead, 3, size, size)
        return x

    def prepare(self, batch: dict[str, Tensor], augment: bool) -> tuple[Tensor, Tensor, Tensor]:
        """Normalised inputs and [-1, 1] targets, with colour and LPE pose jitter and mirroring when augmenting."""
        images = self._images(batch['images'])
        intention = self._images(batch['lpe']) if self.lpe else batch['intention'].to(self.device)
        command = batch['command'].to(self.device).float()
        if augment:
            images = colour_jitter(images, self.train_cfg['colour_jitter'])
            if self.lpe:
                intention = lpe_pose_jitter(intention, **self.train_cfg['lpe_pose_jitter'])
            flip = torch.rand(images.shape[0]) < self.train_cfg['mirror_probability']
            images, intention, command = mirror(images, intention, command, flip.to(self.device),
                                                self.camera_table, self.intention_table)
        images = (images - self.mean) / self.std
        if self.lpe:
            intention = (intention - self.mean) / self.std
        return images, intention, (command / self.scale).clamp(-1, 1)

    def epoch_windows(self, epoch: int) -> list[tuple[int, int]]:
        """This rank's windows: a balanced draw per epoch and resume step (a resumed part-epoch sees new ones)."""
        rng = np.random.default_rng([self.train_cfg['seed'], epoch, self.global_step])
        length = self.train_cfg['sequence_length']
        windows = windows_of(self.train_segments, length, rng)
        balance = self.train_cfg['balance']
        if balance['enabled'] and not self.lpe and windows:
            labels = [self.intention_map[self.dataset.sequences[s].intention[i:i + length].astype(np.int64)]
                      for s, i in windows]
            classes = window_classes(labels, len(self.intentions), balance['min_share'])
            windows = [windows[i] for i in balanced_selection(classes, rng, balance['ratio'])]
        windows = [windows[i] for i in rng.permutation(len(windows))]
        usable = len(windows) - len(windows) % self.dist.world
        return windows[self.dist.rank:usable:self.dist.world]

    def loader(self, windows: list[tuple[int, int]], length: int | None = None) -> torch.utils.data.DataLoader:
        """Batches of windows of `length` frames (default the training length), in the given order."""
        dataset = WindowSet(self.dataset, windows, length or self.train_cfg['sequence_length'], self.intention_map)
        workers = self.train_cfg['num_workers']
        return torch.utils.data.DataLoader(dataset, batch_size=self.train_cfg['batch_size'], shuffle=False,
                                           num_workers=workers, persistent_workers=False,
                                           pin_memory=self.device.type == 'cuda')

    def tbptt(self, images: Tensor, intention: Tensor, target: Tensor) -> float:
        """TBPTT(k1, k2): every k1 steps, backpropagate the last k1 losses through the last k2 steps."""
        k1, k2 = self.train_cfg['k1'], self.train_cfg['k2']
        length = images.shape[1]
        masks = self.model.sample_masks(images.shape[0], images)  # one dropout mask per sequence
        state, done, losses = None, 0, []
        while done < length:
            t = min(done + k1, length)
            start, next_start = max(0, t - k2), max(0, min(t + k1, length) - k2)
            out, snapshot = self.net(images[:, start:t], intention[:, start:t], state, masks,
                                     loss_from=done - start, snapshot_at=next_start - start)
            frames = target[:, done:t]
            loss = (error_weights(frames, self.scale, self.train_cfg['turn_on_the_spot']) * (out - frames) ** 2).mean()
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            nn.utils.clip_grad_norm_(self.model.parameters(), self.train_cfg['grad_clip'])
            self.optimizer.step()
            if self.average is not None:
                self.average.update_parameters(self.model)
            losses.append(float(loss.detach()))
            state, done = snapshot, t
            self.global_step += 1
        return float(np.mean(losses))

    def validate(self, segments: list[Segment] | None = None) -> dict[str, float]:
        """The policy's loss and mean absolute errors (m/s, rad/s) on held-out windows (or these segments), dropout
        off, no truncation."""
        self.policy.eval()
        sums = torch.zeros(4, dtype=torch.float64)  # squared error, |dv|, |dw|, count
        with torch.no_grad():
            for length, windows in validation_windows(self.val_segments if segments is None else segments,
                                                      self.train_cfg['sequence_length'],
                                                      self.train_cfg['k1']).items():
                for batch in self.loader(windows[self.dist.rank::self.dist.world], length):
                    images, intention, target = self.prepare(batch, augment=False)
                    out, _ = self.policy(images, intention)
                    err = (out - target).double().cpu()
                    sums += torch.tensor([float((err ** 2).mean(-1).sum()), float(err[..., 0].abs().sum()),
                                          float(err[..., 1].abs().sum()), float(err[..., 0].numel())])
        self.policy.train()
        if self.dist.world > 1:
            torch.distributed.all_reduce(sums)
        if sums[3] == 0:
            return {}
        n = float(sums[3])
        return {'loss': float(sums[0]) / n, 'mae_linear_mps': float(sums[1]) / n * float(self.scale[0]),
                'mae_angular_radps': float(sums[2]) / n * float(self.scale[1])}

    def run(self, epochs: int, max_minutes: float) -> dict[str, Any]:
        """Train until `epochs` are done or the time budget runs out; save last/best every epoch."""
        from tqdm import tqdm

        if self.dist.main:
            from torch.utils.tensorboard import SummaryWriter
            self.writer = SummaryWriter(str(self.out_dir / 'tensorboard'))
        started, frames, stopped_early = time.monotonic(), 0, False
        history = []
        while self.epoch < epochs and not stopped_early:
            windows = self.epoch_windows(self.epoch)
            if not windows:
                raise DatasetError(f'{self.dataset.root}: no training window of '
                                   f'{self.train_cfg["sequence_length"]} frames (sequences too short?)')
            bar = tqdm(self.loader(windows), desc=f'epoch {self.epoch + 1}/{epochs}',
                       disable=not (self.progress and self.dist.main), leave=False)
            losses = []
            for batch in bar:
                images, intention, target = self.prepare(batch, augment=True)
                losses.append(self.tbptt(images, intention, target))
                frames += images.shape[0] * images.shape[1]
                bar.set_postfix(loss=f'{losses[-1]:.4f}')
                if self.writer:
                    self.writer.add_scalar('train/loss', losses[-1], self.global_step)
                if max_minutes and self._agree_to_stop(time.monotonic() - started > max_minutes * 60):
                    stopped_early = True
                    break
            if not stopped_early:
                self.epoch += 1
                self.scheduler.step()
            val = self.validate()
            record = {'epoch': self.epoch, 'train_loss': float(np.mean(losses)),
                      **{f'val_{k}': v for k, v in val.items()}}
            history.append(record)
            self._log_epoch(record)
        elapsed = time.monotonic() - started
        if self.writer:
            self.writer.close()
        return {'epochs_done': self.epoch, 'stopped_by_time': stopped_early, 'seconds': elapsed,
                'frames_per_s': frames * self.dist.world / max(elapsed, 1e-9), 'best_val_loss': self.best_val,
                'history': history, 'last': str(self.out_dir / 'last.pt'), 'best': str(self.out_dir / 'best.pt')}

    def _agree_to_stop(self, mine: bool) -> bool:
        """All ranks stop together (any one out of time stops everyone), so DDP never waits forever."""
        if self.dist.world == 1:
            return mine
        flag = torch.tensor([1.0 if mine else 0.0], device=self.device)
        torch.distributed.all_reduce(flag)
        return bool(flag.item() > 0)

    def _log_epoch(self, record: dict[str, Any]) -> None:
        """TensorBoard, checkpoints (rank 0)."""
        if not self.dist.main:
            return
        score = record.get('val_loss', record['train_loss'])
        for key, value in record.items():
            if key != 'epoch':
                self.writer.add_scalar(f'epoch/{key}', value, self.epoch)
        self.writer.add_scalar('epoch/lr', self.optimizer.param_groups[0]['lr'], self.epoch)
        improved = score < self.best_val
        self.best_val = min(self.best_val, score)
        payload = self.checkpoint(score)
        save_checkpoint(self.out_dir / 'last.pt', payload)
        if improved:
            save_checkpoint(self.out_dir / 'best.pt', payload)

    def checkpoint(self, score: float) -> dict[str, Any]:
        """The policy file plus what resuming needs."""
        manifest = self.dataset.manifest
        averaging = ({'training_state_dict': {k: v.detach().cpu() for k, v in self.model.state_dict().items()},
                      'ema_updates': int(self.average.n_averaged)} if self.average is not None else {})
        return checkpoint_dict(
            self.policy, self.model_cfg, **averaging, epoch=self.epoch, global_step=self.global_step, val_loss=score,
            best_val_loss=self.best_val, training_config=self.train_cfg,
            optimizer=self.optimizer.state_dict(), scheduler=self.scheduler.state_dict(),
            dataset={'root': str(self.dataset.root), 'frame_stride': manifest['frame_stride'],
                     'frame_period_s': manifest['summary']['frame_period_s'],
                     'image_size': manifest['image_size'], 'intention_rule': manifest.get('intention_rule')},
            **({'initialised_from': self.initialised_from} if self.initialised_from else {}))

    def resume_from(self, path: Path, learning_rate: float | None = None) -> None:
        """Continue a run from its last checkpoint (weights, optimiser, schedule, counters), optionally at a new
        learning rate (later milestones still scale it)."""
        payload = read_checkpoint(path)
        if not resumable(payload):
            raise CheckpointError(f'{path}: has no optimiser state, cannot resume from it '
                                  '(a released checkpoint: start a new run from its weights with --init-from)')
        self._load_weights(path, payload)
        self.optimizer.load_state_dict(payload['optimizer'])
        self.scheduler.load_state_dict(payload['scheduler'])
        if learning_rate is not None:
            self._set_learning_rate(learning_rate)
        self.epoch, self.global_step = int(payload['epoch']), int(payload['global_step'])
        self.initialised_from = payload.get('initialised_from')   # the lineage goes on with the run
        # A validation loss measured on another dataset (a DAgger round's new aggregate) is no bar to beat.
        same_data = payload.get('dataset', {}).get('root') == str(self.dataset.root)
        self.best_val = float(payload['best_val_loss']) if same_data else math.inf

    def start_from_weights(self, path: Path, payload: dict[str, Any], learning_rate: float | None = None) -> None:
        """Fine-tune: another run's weights, this run's fresh optimiser, schedule and counters."""
        self._load_weights(path, payload)
        if learning_rate is not None:
            self._set_learning_rate(learning_rate)
        self.initialised_from = {'path': str(path), 'sha256': file_sha256(path)}

    def _load_weights(self, path: Path, payload: dict[str, Any]) -> None:
        """The checkpoint's weights into this run's model (CheckpointError naming the file when they do not fit):
        the optimiser's own weights where it kept a moving average, which goes on from its policy weights."""
        try:
            self.model.load_state_dict(payload.get('training_state_dict', payload['state_dict']))
            if self.average is not None:
                self.average.module.load_state_dict(payload['state_dict'])
                self.average.n_averaged.fill_(max(1, int(payload.get('ema_updates', 1))))
        except RuntimeError as exc:
            raise CheckpointError(f'{path}: weights do not fit this run\'s model: {exc}') from exc

    def _set_learning_rate(self, rate: float) -> None:
        """Train at this rate from now on (later milestones still scale it)."""
        for group in self.optimizer.param_groups:
            group['lr'] = rate
        self.scheduler._last_lr = [rate] * len(self.optimizer.param_groups)


def _distributed() -> Distributed:
    """Join the torchrun job when one is running (gloo on CPU, NCCL on GPUs)."""
    world = int(os.environ.get('WORLD_SIZE', '1'))
    if world == 1:
        return Distributed()
    backend = 'nccl' if torch.cuda.is_available() else 'gloo'
    if not torch.distributed.is_initialized():
        torch.distributed.init_process_group(backend)
    return Distributed(torch.distributed.get_rank(), world, int(os.environ.get('LOCAL_RANK', '0')))


def train(config: str | Path | dict[str, Any] | None, data_dir: str | Path, out_dir: str | Path,
          epochs: int | None = None, max_minutes: float | None = None, resume: bool = False,
          progress: bool = True, device: str | None = None, learning_rate: float | None = None,
          dropout: float | None = None, init_from: str | Path | None = None,
          ema_decay: float | None = None) -> dict[str, Any]:
    """Train a controller from a config (file or dict) on a dataset folder into out_dir.

    Writes out_dir/{last.pt, best.pt, config.json, summary.json, tensorboard/}; `epochs` and
    `max_minutes` override the config (for short CPU runs); `resume` continues out_dir/last.pt, at
    `learning_rate` when given (a continuation round that should move the weights less) and at
    `dropout` when given (the weights fit any rate; the small DECISION fits its data better without).
    `init_from` starts a new run from another checkpoint's weights and model (a released one has no
    optimiser to resume): the config gives the training settings, `learning_rate` and `dropout` may override.
    `ema_decay` (either way of going on) saves the moving average of the weights as the policy from now on.
    Returns the summary (epochs done, best validation loss, frames/s, checkpoint paths)."""
    out_dir = Path(out_dir)
    last = out_dir / 'last.pt'
    if resume and init_from is not None:
        raise ConfigError(f'--init-from {init_from} starts a new run from its weights, --resume continues '
                          f'{last}: give one of them')
    if resume:
        if not last.is_file():
            raise CheckpointError(f'{last}: nothing to resume (no last checkpoint in {out_dir})')
        stored = read_checkpoint(last)
        config = {'model': stored['model_config'], 'training': stored['training_config']}
    elif last.exists():
        raise ConfigError(f'{out_dir}: already holds a run (last.pt); use --resume or another --out')
    continuing = resume or init_from is not None
    _check_continuation_setting('learning rate', learning_rate, 'a positive rate', 'training.base_lr', continuing,
                                learning_rate is not None and learning_rate > 0)
    _check_continuation_setting('dropout', dropout, 'a rate in [0, 1)', 'model.dropout', continuing,
                                dropout is not None and 0.0 <= dropout < 1.0)
    _check_continuation_setting('EMA decay', ema_decay, 'a decay in [0, 1)', 'training.ema_decay', continuing,
                                ema_decay is not None and 0.0 <= ema_decay < 1.0)
    cfg = load_config(config)
    if ema_decay is not None:
        cfg['training']['ema_decay'] = ema_decay
    source = read_checkpoint(init_from) if init_from is not None else None
    if source is not None:
        cfg['model'] = model_config_only(source['model_config'])   # the weights fix the network's shape
    if dropout is not None:
        cfg['model']['dropout'] = dropout
    train_cfg = cfg['training']
    if train_cfg['threads']:
        torch.set_num_threads(train_cfg['threads'])
    dist = _distributed()
    torch.manual_seed(train_cfg['seed'] + 1000 * dist.rank)
    target = torch.device(device or (f'cuda:{dist.local_rank}' if torch.cuda.is_available() else 'cpu'))
    dataset = open_dataset(data_dir)
    if dist.main:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / 'config.json').write_text(json.dumps(cfg, indent=2))
    trainer = Trainer(cfg, dataset, out_dir, dist, target, progress)
    if resume:
        trainer.resume_from(last, learning_rate)
    elif source is not None:
        trainer.start_from_weights(Path(init_from), source, learning_rate)
    summary = trainer.run(epochs if epochs is not None else train_cfg['epochs'],
                          max_minutes if max_minutes is not None else train_cfg['max_minutes'])
    summary['world_size'] = dist.world
    if dist.main:
        (out_dir / 'summary.json').write_text(json.dumps(summary, indent=2))
    if dist.world > 1:
        torch.distributed.barrier()
        torch.distributed.destroy_process_group()
    return summary


def validate_checkpoint(checkpoint: str | Path, data_dir: str | Path, device: str | None = None) -> dict[str, Any]:
    """A checkpoint's loss and mean absolute errors on every frame of a dataset, as training validates.

    Offline: how well it predicts those labels, e.g. the same episodes recorded with the LPE image drawn from
    the true pose and from drifting odometry (`generate --localisation`), or real teleoperation bags."""
    payload = read_checkpoint(checkpoint)
    cfg = load_config({'model': model_config_only(payload['model_config']),
                       'training': {**payload.get('training_config', {}), 'val_fraction': 0.0}})
    dataset = open_dataset(data_dir)
    trainer = Trainer(cfg, dataset, Path(data_dir), Distributed(), torch.device(device or 'cpu'), progress=False)
    trainer.start_from_weights(Path(checkpoint), payload)
    every_frame = trainer.train_segments   # val_fraction 0: the whole dataset
    scores = trainer.validate(every_frame)
    if not scores:
        raise DatasetError(f'{data_dir}: no window of {cfg["training"]["k1"]} frames to score')
    return {'checkpoint': str(checkpoint), 'data': str(data_dir),
            'frames': sum(s.stop - s.start for s in every_frame), **scores}


def _check_continuation_setting(name: str, value: float | None, expected: str, config_key: str, continuing: bool,
                                valid: bool) -> None:
    """--lr, --dropout and --ema-decay change a run that goes on from earlier weights; a new run reads its config."""
    if value is not None and not (continuing and valid):
        raise ConfigError(f'{name} {value}: only {expected} for a run that goes on from earlier weights '
                          f'(--resume or --init-from); a new run takes {config_key} from its config')


def main(argv: list[str] | None = None) -> int:
    """What torchrun starts: `torchrun --nproc-per-node N -m intentionnet_controller.training ...`."""
    import argparse

    from .commands import add_train_arguments, run_train

    parser = argparse.ArgumentParser(prog='intentionnet_controller.training', description=train.__doc__)
    add_train_arguments(parser)
    return run_train(parser.parse_args(argv))


if __name__ == '__main__':
    raise SystemExit(main())
