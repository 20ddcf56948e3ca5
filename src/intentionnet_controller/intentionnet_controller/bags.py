"""Read recorded ROS 2 bags (MCAP or sqlite3, via rosbags) into synchronised, labelled frames.

Pass one reads only timestamps and the small messages (commands, intentions) and pairs every
centre frame with the nearest left and right frames, the latest intention and the first command
after it. Pass two decodes just the images that were kept, so hours of video never sit in memory.
All times are the bag's receive (log) times, which every topic has, Twist included.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .images import resize_rgb, rgb_from_fields

CAMERAS = ('left', 'center', 'right')
EXPECTED_TYPES = {
    'left': 'sensor_msgs/msg/Image', 'center': 'sensor_msgs/msg/Image', 'right': 'sensor_msgs/msg/Image',
    'cmd_vel': 'geometry_msgs/msg/Twist', 'intention': 'std_msgs/msg/String', 'lpe': 'sensor_msgs/msg/Image',
}


# metadata.yaml custom_data key of the DLM rule (planner settings, JSON) a bag's intentions were issued under
INTENTION_RULE_KEY = 'intentionnet.intention_rule'


class BagError(ValueError):
    """A bag cannot be used; the message names the bag and, where known, the topic."""


@dataclass
class SyncedFrame:
    """One training/replay sample: which messages make it up, its intention and its label."""

    time_ns: int
    images: dict[str, int]             # camera (and 'lpe') -> ordinal of the message on its topic
    intention: str
    linear: float
    angular: float


@dataclass
class BagIndex:
    """The synchronised frames of one bag and what was dropped on the way."""

    path: Path
    frames: list[SyncedFrame]
    broken_after: list[int]            # frame i ends a run: the next frame is not contiguous with it
    counts: dict[str, int] = field(default_factory=dict)
    duration_s: float = 0.0
    intention_rule: dict[str, Any] | None = None   # None: the recording does not say (a plain teleoperation bag)


def _normalise_topic(name: str) -> str:
    return name if name.startswith('/') else '/' + name


@contextmanager
def open_reader(path: Path) -> Iterator[Any]:
    """An opened rosbags AnyReader (closed on exit), or BagError naming the bag."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise BagError(f'{path}: bag not found')
    try:
        reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as exc:  # rosbags raises several error types for damaged bags
        raise BagError(f'{path}: cannot open the bag (corrupt, truncated or not a ROS 2 bag): {exc}') from exc
    try:
        yield reader
    finally:
        reader.close()


def topic_connections(reader, path: Path, topics: dict[str, str]) -> dict[str, list]:
    """The connections of each configured topic; a missing or mistyped topic is an error naming it."""
    found: dict[str, list] = {}
    available = sorted({c.topic for c in reader.connections})
    for role, name in topics.items():
        if not name:
            continue
        conns = [c for c in reader.connections if c.topic == _normalise_topic(name)]
        if not conns:
            raise BagError(f'{path}: topic "{name}" (dataset.topics.{role}) is not in the bag; '
                           f'it has: {", ".join(available) or "no topics"}')
        wrong = [c.msgtype for c in conns if c.msgtype != EXPECTED_TYPES[role]]
        if wrong:
            raise BagError(f'{path}: topic "{name}" has type {wrong[0]}, expected {EXPECTED_TYPES[role]}')
        found[role] = conns
    return found


def _read(reader, path: Path, connections: list) -> Iterator[tuple[Any, int, bytes]]:
    """Messages in time order; a read failure becomes BagError naming the bag and the last topic."""
    last_topic = 'none yet'
    try:
        for conn, stamp, raw in reader.messages(connections=connections):
            last_topic = conn.topic
            yield conn, stamp, raw
    except BagError:
        raise
    except Exception as exc:
        raise BagError(f'{path}: the bag is damaged or truncated (reading stopped after topic "{last_topic}"): '
                       f'{type(exc).__name__}: {exc}') from exc


def _deserialize(reader, path: Path, conn, raw: bytes):
    """Decode one message; a bad payload names the topic."""
    try:
        return reader.deserialize(raw, conn.msgtype)
    except Exception as exc:
        raise BagError(f'{path}: topic "{conn.topic}": a message cannot be decoded: {exc}') from exc


def index_bag(path: str | Path, dataset_config: dict[str, Any]) -> BagIndex:
    """Pass one: synchronise cameras, intention and label by receive time."""
    path = Path(path)
    topics = dataset_config['topics']
    times: dict[str, list[int]] = {role: [] for role in topics if topics[role]}
    commands: list[tuple[float, float]] = []
    intentions: list[str] = []
    with open_reader(path) as reader:
        conns = topic_connections(reader, path, topics)
        role_of = {c.id: role for role, cs in conns.items() for c in cs}
        for conn, stamp, raw in _read(reader, path, [c for cs in conns.values() for c in cs]):
            role = role_of[conn.id]
            times[role].append(stamp)
            if role == 'cmd_vel':
                msg = _deserialize(reader, path, conn, raw)
                commands.append((float(msg.linear.x), float(msg.angular.z)))
            elif role == 'intention':
                intentions.append(_deserialize(reader, path, conn, raw).data.strip())
        duration = (reader.end_time - reader.start_time) / 1e9 if reader.message_count else 0.0
    if not times['center']:
        raise BagError(f'{path}: topic "{topics["center"]}" has no messages')
    index = _synchronise(path, {k: np.asarray(v, dtype=np.int64) for k, v in times.items()},
                         np.asarray(commands, dtype=np.float64).reshape(-1, 2), intentions, dataset_config, duration)
    index.intention_rule = recorded_intention_rule(path)
    return index


def recorded_intention_rule(path: Path) -> dict[str, Any] | None:
    """The DLM rule in a bag folder's metadata.yaml custom_data, if it records one."""
    import json

    import yaml

    metadata = path / 'metadata.yaml'
    if not metadata.is_file():
        return None
    try:
        info = yaml.safe_load(metadata.read_text())['rosbag2_bagfile_information']
        text = (info.get('custom_data') or {}).get(INTENTION_RULE_KEY)
        return None if text is None else dict(json.loads(text))
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        raise BagError(f'{metadata}: custom_data "{INTENTION_RULE_KEY}" is not a JSON mapping '
                       f'({type(exc).__name__}: {exc})') from exc


def _nearest(times: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the nearest time for each target, and the absolute distance in ns."""
    if times.size == 0:
        return np.zeros(targets.size, dtype=np.int64), np.full(targets.size, np.iinfo(np.int64).max)
    right = np.clip(np.searchsorted(times, targets), 0, times.size - 1)
    left = np.clip(right - 1, 0, times.size - 1)
    pick = np.where(np.abs(times[left] - targets) <= np.abs(times[right] - targets), left, right)
    return pick, np.abs(times[pick] - targets)


def _synchronise(path: Path, times: dict[str, np.ndarray], commands: np.ndarray, intentions: list[str],
                 cfg: dict[str, Any], duration: float) -> BagIndex:
    """Pair each centre frame with its partners; frames that cannot be paired break the run."""
    centre = times['center']
    slop_ns = int(cfg['sync_slop_s'] * 1e9)
    valid = np.ones(centre.size, dtype=bool)
    counts = {'centre_frames': int(centre.size)}
    partners: dict[str, np.ndarray] = {'center': np.arange(centre.size)}
    for camera in ('left', 'right'):
        partners[camera], distance = _nearest(times[camera], centre)
        counts[f'no_{camera}_within_slop'] = int((distance > slop_ns).sum())
        valid &= distance <= slop_ns
    latest_intention = np.searchsorted(times['intention'], centre, side='right') - 1
    counts['no_intention_yet'] = int((latest_intention < 0).sum())
    valid &= latest_intention >= 0
    words = np.asarray(intentions + [''], dtype=object)[np.where(latest_intention >= 0, latest_intention, -1)]
    known = np.isin(words, cfg['intentions'])
    counts['unknown_intention'] = int((~known & (latest_intention >= 0)).sum())
    valid &= known
    label = np.searchsorted(times['cmd_vel'], centre, side='right')
    has_label = label < times['cmd_vel'].size
    delay = np.full(centre.size, np.iinfo(np.int64).max)
    delay[has_label] = times['cmd_vel'][label[has_label]] - centre[has_label]
    labelled = has_label & (delay <= int(cfg['max_label_delay_s'] * 1e9))
    counts['no_label'] = int((~labelled).sum())
    valid &= labelled
    if 'lpe' in times:
        partners['lpe'] = np.searchsorted(times['lpe'], centre, side='right') - 1
        counts['no_lpe_yet'] = int((partners['lpe'] < 0).sum())
        valid &= partners['lpe'] >= 0
    frames, broken_after, previous = [], [], None
    max_gap_ns = int(cfg['max_gap_s'] * 1e9)
    for i in np.flatnonzero(valid):
        if previous is not None and (i != previous + 1 or centre[i] - centre[previous] > max_gap_ns):
            broken_after.append(len(frames) - 1)
        frames.append(SyncedFrame(int(centre[i]), {role: int(idx[i]) for role, idx in partners.items()},
                                  str(words[i]), float(commands[label[i], 0]), float(commands[label[i], 1])))
        previous = i
    counts['synchronised_frames'] = len(frames)
    return BagIndex(path, frames, broken_after, counts, duration)


def split_sequences(index: BagIndex, stride: int, min_frames: int) -> list[list[SyncedFrame]]:
    """Contiguous runs, split at gaps, thinned to every stride-th frame, short runs dropped."""
    runs, start = [], 0
    for end in [*index.broken_after, len(index.frames) - 1]:
        run = index.frames[start:end + 1][::stride]
        if len(run) >= min_frames:
            runs.append(run)
        start = end + 1
    return runs


def decode_frames(path: str | Path, frames: list[SyncedFrame], dataset_config: dict[str, Any],
                  image_size: int) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
    """Pass two: yield (frame number, {camera or 'lpe': SxSx3 uint8}) in frame order."""
    path = Path(path)
    topics = {role: name for role, name in dataset_config['topics'].items()
              if role in (*CAMERAS, 'lpe') and name}
    wanted: dict[tuple[str, int], list[int]] = {}
    for number, frame in enumerate(frames):
        for role, ordinal in frame.images.items():
            wanted.setdefault((role, ordinal), []).append(number)
    parts = len(frames[0].images) if frames else 0
    pending: dict[int, dict[str, np.ndarray]] = {}
    next_out = 0
    ordinals = dict.fromkeys(topics, -1)
    with open_reader(path) as reader:
        conns = topic_connections(reader, path, topics)
        role_of = {c.id: role for role, cs in conns.items() for c in cs}
        for conn, _stamp, raw in _read(reader, path, [c for cs in conns.values() for c in cs]):
            role = role_of[conn.id]
            ordinals[role] += 1
            users = wanted.pop((role, ordinals[role]), None)
            if not users:
                continue
            msg = _deserialize(reader, path, conn, raw)
            try:
                image = resize_rgb(rgb_from_fields(msg.encoding, msg.height, msg.width, msg.step, msg.data),
                                   image_size)
            except ValueError as exc:
                raise BagError(f'{path}: topic "{conn.topic}": {exc}') from exc
            for number in users:
                pending.setdefault(number, {})[role] = image
            while next_out in pending and len(pending[next_out]) == parts:
                yield next_out, pending.pop(next_out)
                next_out += 1
    if next_out < len(frames):
        raise BagError(f'{path}: the bag ended before frame {next_out} of {len(frames)} could be decoded')
