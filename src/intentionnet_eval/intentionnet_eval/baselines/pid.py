"""PID path tracker: steers at a lookahead point on the planned path; no obstacle avoidance (the paper's PID)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from intentionnet_common.geometry import Pose2D, wrap_angle
from intentionnet_eval.baselines.path import PathController, VelocityLimits


@dataclass(frozen=True)
class PIDGains:
    """Heading PID on the bearing to a lookahead point, speed slowed by the heading error."""

    kp: float = 1.6
    ki: float = 0.05
    kd: float = 0.15
    integral_limit: float = 1.0
    lookahead_m: float = 1.2
    rotate_in_place_rad: float = 1.0
    goal_tolerance_m: float = 0.5
    slow_down_m: float = 1.5


class PIDTracker(PathController):
    """A controller callable: `step(pose, dt)` gives the next (linear, angular) command toward the path."""

    name = 'pid'

    def __init__(self, gains: PIDGains | None = None, limits: VelocityLimits | None = None):
        self.gains = gains or PIDGains()
        super().__init__(limits, self.gains.goal_tolerance_m)

    def reset(self) -> None:
        """Forget the integral and the last error too."""
        super().reset()
        self._integral = 0.0
        self._last_error: float | None = None

    def step(self, pose: Pose2D, dt: float, scan: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float, float]:
        """One control period; the scan is accepted for a common signature and ignored (no avoidance)."""
        del scan
        if self.follower is None or dt <= 0.0:
            return self._emit((0.0, 0.0), max(dt, 1e-3))
        self.follower.update(pose.x, pose.y)
        if self.arrived(pose):
            return self._emit((0.0, 0.0), dt)
        target = self.follower.lookahead(self.gains.lookahead_m)
        error = wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.yaw)
        self._integral = float(np.clip(self._integral + error * dt, -self.gains.integral_limit,
                                       self.gains.integral_limit))
        derivative = 0.0 if self._last_error is None else wrap_angle(error - self._last_error) / dt
        self._last_error = error
        angular = self.gains.kp * error + self.gains.ki * self._integral + self.gains.kd * derivative
        to_goal = float(np.hypot(*(self.follower.path[-1] - [pose.x, pose.y])))
        speed = self.limits.max_linear_mps * min(1.0, to_goal / self.gains.slow_down_m) * max(0.0, math.cos(error))
        if abs(error) > self.gains.rotate_in_place_rad:
            speed = 0.0
        return self._emit((speed, angular), dt)

    def _emit(self, target: tuple[float, float], dt: float) -> tuple[float, float]:
        """Apply the acceleration limits and remember the command."""
        self.command = self.limits.ramp(self.command, target, dt)
        return self.command
