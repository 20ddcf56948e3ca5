"""Pytest plugin loaded by every package's tests: each test process gets its own ROS domain."""

from __future__ import annotations

from intentionnet_common.testing import claim_ros_domain


def pytest_configure(config) -> None:
    """Claim a domain before any test can call rclpy.init."""
    claim_ros_domain()
