"""Read odometry and reference poses out of a ROS 2 bag (MCAP or sqlite3) with rosbags, for replays."""

from __future__ import annotations

from pathlib import Path

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from intentionnet_common.geometry import Pose2D, yaw_from_quaternion


def read_poses(bag: str | Path, topic: str) -> list[tuple[float, Pose2D]]:
    """(header stamp in seconds, planar pose) of every Odometry or PoseWithCovarianceStamped on `topic`."""
    path = Path(bag)
    if not path.exists():
        raise FileNotFoundError(f'{path}: no such bag')
    # Bags written with embedded message definitions (MCAP) use those; others fall back to Jazzy's.
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        if not connections:
            topics = ', '.join(sorted({c.topic for c in reader.connections}))
            raise ValueError(f'{path}: no topic {topic} (topics: {topics})')
        poses = []
        for connection, _, raw in reader.messages(connections=connections):
            message = reader.deserialize(raw, connection.msgtype)
            pose = message.pose.pose
            q = pose.orientation
            stamp = message.header.stamp.sec + message.header.stamp.nanosec * 1e-9
            poses.append((stamp, Pose2D(pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))))
    return poses
