"""ROS message helpers shared by nodes, recorders and players: type lookup by name, stamps, planar poses."""

from __future__ import annotations

import importlib

from intentionnet_common.geometry import Pose2D, quaternion_from_yaw, yaw_from_quaternion


def message_class(type_name: str):
    """'sensor_msgs/msg/Image' -> the rclpy message class (None where the package is not installed)."""
    package, kind, name = type_name.split('/')
    try:
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ImportError, AttributeError):
        return None


def stamp_seconds(stamp) -> float:
    """A builtin_interfaces/Time (rclpy or rosbags) in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


def pose2d_from_msg(pose) -> Pose2D:
    """A geometry_msgs/Pose (rclpy or rosbags) as a planar pose, roll and pitch dropped."""
    q = pose.orientation
    return Pose2D(pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))


def set_pose(msg_pose, pose: Pose2D) -> None:
    """Write a planar pose into a geometry_msgs/Pose (z and the tilt stay zero)."""
    msg_pose.position.x, msg_pose.position.y = pose.x, pose.y
    o = msg_pose.orientation
    o.x, o.y, o.z, o.w = quaternion_from_yaw(pose.yaw)
