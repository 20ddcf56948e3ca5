"""ROS message helpers shared by nodes, recorders and players: type lookup by name, stamps in seconds."""

from __future__ import annotations

import importlib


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
