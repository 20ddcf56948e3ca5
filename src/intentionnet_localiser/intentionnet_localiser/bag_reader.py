"""Read odometry, reference poses and GPS fixes out of a ROS 2 bag (MCAP or sqlite3) with rosbags, for replays."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from intentionnet_common.geometry import Pose2D
from intentionnet_common.messages import pose2d_from_msg, stamp_seconds
from intentionnet_localiser.gps import GpsFix, horizontal_std


def _messages(bag: str | Path, topic: str, required: bool) -> Iterator[Any]:
    """Decoded messages of one topic; a missing topic is an error only when required."""
    path = Path(bag)
    if not path.exists():
        raise FileNotFoundError(f'{path}: no such bag')
    # Bags written with embedded message definitions (MCAP) use those; others fall back to Jazzy's.
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        if not connections:
            if required:
                topics = ', '.join(sorted({c.topic for c in reader.connections}))
                raise ValueError(f'{path}: no topic {topic} (topics: {topics})')
            return
        for connection, _, raw in reader.messages(connections=connections):
            yield reader.deserialize(raw, connection.msgtype)


def read_poses(bag: str | Path, topic: str) -> list[tuple[float, Pose2D]]:
    """(header stamp in seconds, planar pose) of every Odometry or PoseWithCovarianceStamped on `topic`."""
    poses = []
    for message in _messages(bag, topic, required=True):
        poses.append((stamp_seconds(message.header.stamp), pose2d_from_msg(message.pose.pose)))
    return poses


def read_fixes(bag: str | Path, topic: str) -> list[GpsFix]:
    """Every NavSatFix on `topic` (none when the bag has no such topic: indoor runs have no GPS)."""
    return [GpsFix(stamp_seconds(m.header.stamp), m.latitude, m.longitude, m.status.status,
                   horizontal_std(list(m.position_covariance), m.position_covariance_type))
            for m in _messages(bag, topic, required=False)]
