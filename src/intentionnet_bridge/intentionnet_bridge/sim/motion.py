"""How the simulated Spot follows velocity commands: limits, a first-order lag and acceleration limits."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MOTION_DEFAULTS = {
    'max_linear_mps': 1.6, 'max_lateral_mps': 0.5, 'max_angular_radps': 1.5,
    'max_linear_accel_mps2': 1.5, 'max_angular_accel_radps2': 3.0, 'lag_s': 0.15}


@dataclass
class VelocityModel:
    """Body velocity (forward, lateral, yaw rate) that lags the command and respects the Spot's limits."""

    max_linear_mps: float
    max_lateral_mps: float
    max_angular_radps: float
    max_linear_accel_mps2: float
    max_angular_accel_radps2: float
    lag_s: float

    def __post_init__(self) -> None:
        self.velocity = np.zeros(3)

    def reset(self) -> None:
        """Standing still."""
        self.velocity = np.zeros(3)

    def update(self, command: tuple[float, float, float], dt: float) -> np.ndarray:
        """The velocity after dt seconds of following `command` (forward, lateral, angular)."""
        limits = np.array([self.max_linear_mps, self.max_lateral_mps, self.max_angular_radps])
        target = np.clip(np.asarray(command, float), -limits, limits)
        if not np.all(np.isfinite(target)):
            target = np.zeros(3)
        blend = 1.0 - math.exp(-dt / self.lag_s) if self.lag_s > 0 else 1.0
        wanted = self.velocity + blend * (target - self.velocity)
        accel = np.array([self.max_linear_accel_mps2, self.max_linear_accel_mps2, self.max_angular_accel_radps2])
        self.velocity = self.velocity + np.clip(wanted - self.velocity, -accel * dt, accel * dt)
        return self.velocity.copy()


def integrate(x: float, y: float, yaw: float, velocity: np.ndarray, dt: float) -> tuple[float, float, float]:
    """Exact SE(2) motion under a constant body velocity for dt seconds."""
    vx, vy, omega = (float(v) for v in velocity)
    dyaw = omega * dt
    if abs(dyaw) < 1e-9:
        fx, fy = vx * dt, vy * dt
    else:
        sin_term, cos_term = math.sin(dyaw) / omega, (1.0 - math.cos(dyaw)) / omega
        fx, fy = sin_term * vx - cos_term * vy, cos_term * vx + sin_term * vy
    c, s = math.cos(yaw), math.sin(yaw)
    return x + c * fx - s * fy, y + s * fx + c * fy, yaw + dyaw
