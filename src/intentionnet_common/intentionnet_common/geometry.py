"""Planar (SE(2)) pose helpers shared by every package; REP 103: x forward, y left, yaw CCW."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in metres and radians."""

    x: float
    y: float
    yaw: float

    def compose(self, delta: Pose2D) -> Pose2D:
        """Apply a body-frame increment (self ⊕ delta)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            self.x + c * delta.x - s * delta.y,
            self.y + s * delta.x + c * delta.y,
            wrap_angle(self.yaw + delta.yaw),
        )

    def inverse(self) -> Pose2D:
        """The pose that undoes this one (self ⊕ inverse = identity)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, wrap_angle(-self.yaw))

    def between(self, other: Pose2D) -> Pose2D:
        """The increment that takes self to other, in self's body frame."""
        return self.inverse().compose(other)


def wrap_angle(angle: float) -> float:
    """Wrap to [-pi, pi) so differences of headings stay small."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Heading of a quaternion, ignoring roll and pitch."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation about +z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)
