"""A synthetic walk for the localiser tests: ground truth, odometry with a chosen drift, noisy GPS."""

from __future__ import annotations

import math

import numpy as np
from pyproj import Transformer

from intentionnet_common.geometry import Pose2D
from intentionnet_localiser.gps import GpsFix
from intentionnet_localiser.localiser import Localiser

EPSG = 32616  # Evanston, IL (Northwestern campus)
ORIGIN_E, ORIGIN_N = 446_000.0, 4_656_000.0
_TO_LATLON = Transformer.from_crs(EPSG, 4326, always_xy=True)


def utm(x: float, y: float) -> tuple[float, float]:
    """Site-local metres to UTM, so test numbers stay small."""
    return ORIGIN_E + x, ORIGIN_N + y


class Walk:
    """Drives a Localiser: truth moves by (v, w); odometry sees (scale * v, w + yaw_bias) in a rotated frame."""

    def __init__(self, localiser: Localiser, start: Pose2D, odom_frame_yaw: float = 0.0, scale: float = 1.0,
                 yaw_bias: float = 0.0, gps_std: float = 0.5, seed: int = 0, rate_hz: float = 20.0):
        self.localiser = localiser
        self.truth = start
        self.odom = Pose2D(0.0, 0.0, start.yaw - odom_frame_yaw)
        self.scale, self.yaw_bias, self.gps_std = scale, yaw_bias, gps_std
        self.dt = 1.0 / rate_hz
        self.time = 100.0
        self.rng = np.random.default_rng(seed)
        self.poses: list[Pose2D | None] = []
        self._next_fix = self.time

    def step(self, v: float, w: float) -> None:
        """Advance one odometry period and feed the odometry to the localiser."""
        self.time += self.dt
        self.truth = self.truth.compose(Pose2D(v * self.dt, 0.0, w * self.dt))
        self.odom = self.odom.compose(Pose2D(self.scale * v * self.dt, 0.0, (w + self.yaw_bias) * self.dt))
        self.localiser.update_odometry(self.time, self.odom)
        self.poses.append(self.localiser.pose)

    def fix(self, offset: tuple[float, float] = (0.0, 0.0), std: float | None = None, status: int = 0) -> str | None:
        """A fix at the true position plus noise and an offset (multipath); returns the localiser's grade."""
        std = self.gps_std if std is None else std
        noise = self.rng.normal(0.0, self.gps_std, 2)
        east, north = utm(self.truth.x + offset[0] + noise[0], self.truth.y + offset[1] + noise[1])
        lon, lat = _TO_LATLON.transform(east, north)
        return self.localiser.update_gps(GpsFix(self.time, lat, lon, status, std))

    def walk(self, seconds: float, v: float = 1.2, w: float = 0.0, gps: bool = True) -> list[str | None]:
        """Walk for a while, with a fix every second when gps is on; returns the fix grades."""
        grades = []
        for _ in range(round(seconds / self.dt)):
            self.step(v, w)
            if gps and self.time >= self._next_fix:
                grades.append(self.fix())
            if self.time >= self._next_fix:
                self._next_fix += 1.0
        return grades

    def error(self) -> float:
        """Distance between the localiser's pose (in site metres) and the truth."""
        pose = self.localiser.pose
        x, y = (pose.x - ORIGIN_E, pose.y - ORIGIN_N) if self.localiser.layer == 'utm' else (pose.x, pose.y)
        return math.hypot(x - self.truth.x, y - self.truth.y)

    def largest_step(self) -> float:
        """The largest pose change between consecutive odometry messages (a jump shows here)."""
        pairs = zip(self.poses, self.poses[1:], strict=False)
        return max(math.hypot(b.x - a.x, b.y - a.y) for a, b in pairs if a is not None and b is not None)
