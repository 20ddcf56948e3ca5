"""Pytest plugin loaded by every package's tests: each test process gets its own ROS domain."""

from __future__ import annotations

from intentionnet_common.testing import claim_ros_domain

# lark (pulled in by the ROS 2 wheels' launch and rosidl tooling) still imports sre_parse / sre_constants, which
# Python 3.11 deprecates: not ours to fix, and it buries our own warnings in every package's summary.
THIRD_PARTY_WARNINGS = (r'ignore:module .sre_(parse|constants). is deprecated:DeprecationWarning',)


def pytest_configure(config) -> None:
    """Claim a domain before any test can call rclpy.init, and silence known third-party warnings."""
    claim_ros_domain()
    for line in THIRD_PARTY_WARNINGS:
        config.addinivalue_line('filterwarnings', line)
