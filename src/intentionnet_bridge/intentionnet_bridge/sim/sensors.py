"""Drifting odometry and GPS with noise, multipath jumps and outages: the error models the localiser must live with."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from intentionnet_common.geometry import Pose2D

# Defaults give about 15 m of position error over a 1 km route (the paper's Spot odometry):
# 1% scale error (10 m along track), a heading bias of 2e-5 rad/m (10 m across track on a straight
# kilometre) and heading noise of 3e-4 rad/sqrt(m) (about 5 m across track, 1 sigma).
ODOMETRY_DEFAULTS = {'scale_error': 0.01, 'yaw_bias_rad_per_m': 2.0e-5, 'xy_noise_m_per_sqrt_m': 0.01,
                     'yaw_noise_rad_per_sqrt_m': 3.0e-4, 'yaw_rate_scale_error': 0.0}
GPS_DEFAULTS = {'sigma_m': 1.5, 'bias_sigma_m': 1.0, 'bias_time_s': 60.0, 'near_building_m': 15.0,
                'multipath_per_s': 0.02, 'multipath_jump_m': [5.0, 20.0], 'multipath_duration_s': [2.0, 8.0],
                'outage_per_s': 0.01, 'outage_duration_s': [5.0, 20.0]}


@dataclass
class OdometryModel:
    """Integrates true body-frame increments into a drifting odom pose (scale error, heading bias, noise)."""

    scale_error: float
    yaw_bias_rad_per_m: float
    xy_noise_m_per_sqrt_m: float
    yaw_noise_rad_per_sqrt_m: float
    yaw_rate_scale_error: float
    rng: np.random.Generator

    def __post_init__(self) -> None:
        self.pose = Pose2D(0.0, 0.0, 0.0)
        self.distance_m = 0.0

    def reset(self, pose: Pose2D = Pose2D(0.0, 0.0, 0.0)) -> None:  # noqa: B008 - immutable default
        """Restart the odom frame at `pose`."""
        self.pose = pose
        self.distance_m = 0.0

    def measure(self, increment: Pose2D) -> Pose2D:
        """The increment as the odometry reports it."""
        distance = math.hypot(increment.x, increment.y)
        xy_sigma = self.xy_noise_m_per_sqrt_m * math.sqrt(distance)
        yaw_sigma = self.yaw_noise_rad_per_sqrt_m * math.sqrt(distance)
        scale = 1.0 + self.scale_error
        return Pose2D(increment.x * scale + self.rng.normal(0.0, xy_sigma),
                      increment.y * scale + self.rng.normal(0.0, xy_sigma),
                      increment.yaw * (1.0 + self.yaw_rate_scale_error) + self.yaw_bias_rad_per_m * distance
                      + self.rng.normal(0.0, yaw_sigma))

    def integrate(self, increment: Pose2D) -> Pose2D:
        """Add one true increment; returns the new odom pose."""
        self.distance_m += math.hypot(increment.x, increment.y)
        self.pose = self.pose.compose(self.measure(increment))
        return self.pose


@dataclass(frozen=True)
class GpsReference:
    """How world metres map to latitude/longitude, and how far a world point is from the nearest building."""

    to_latlon: Callable[[float, float], tuple[float, float]]
    building_distance: Callable[[float, float], float]

    @classmethod
    def flat(cls, latitude: float, longitude: float,
             building_distance: Callable[[float, float], float] | None = None) -> GpsReference:
        """A local east-north tangent plane at (latitude, longitude): good to centimetres over a few km."""
        metres_per_deg_lat = 111_132.954 - 559.822 * math.cos(2 * math.radians(latitude))
        metres_per_deg_lon = 111_412.84 * math.cos(math.radians(latitude))
        return cls(lambda x, y: (latitude + y / metres_per_deg_lat, longitude + x / metres_per_deg_lon),
                   building_distance or (lambda x, y: math.inf))


@dataclass(frozen=True)
class GpsFix:
    """One GPS reading: position, whether it is valid, and the error it claims."""

    latitude: float
    longitude: float
    valid: bool
    sigma_m: float
    multipath: bool


class GpsModel:
    """White noise plus a slow bias; multipath jumps and outages near buildings; no fix indoors."""

    def __init__(self, config: dict, rng: np.random.Generator):
        self.config = config
        self.rng = rng
        self.reset()

    def reset(self) -> None:
        """Clear the bias, any jump and any outage."""
        self.bias = self.rng.normal(0.0, self.config['bias_sigma_m'], 2)
        self.jump = np.zeros(2)
        self.jump_left_s = 0.0
        self.outage_left_s = 0.0

    def advance(self, dt: float, near_building: bool, indoor: bool) -> None:
        """Evolve the bias and start or end jumps and outages over dt seconds."""
        c = self.config
        decay = math.exp(-dt / c['bias_time_s'])
        self.bias = self.bias * decay + self.rng.normal(0.0, c['bias_sigma_m'] * math.sqrt(1 - decay**2), 2)
        self.jump_left_s = max(0.0, self.jump_left_s - dt)
        self.outage_left_s = max(0.0, self.outage_left_s - dt)
        if not near_building or indoor:
            return
        if self.jump_left_s == 0.0 and self.rng.random() < c['multipath_per_s'] * dt:
            angle = self.rng.uniform(0, 2 * math.pi)
            self.jump = self.rng.uniform(*c['multipath_jump_m']) * np.array([math.cos(angle), math.sin(angle)])
            self.jump_left_s = self.rng.uniform(*c['multipath_duration_s'])
        if self.outage_left_s == 0.0 and self.rng.random() < c['outage_per_s'] * dt:
            self.outage_left_s = self.rng.uniform(*c['outage_duration_s'])

    def fix(self, reference: GpsReference, x: float, y: float, indoor: bool) -> GpsFix:
        """A reading at the true world position (x, y)."""
        if indoor or self.outage_left_s > 0.0:
            return GpsFix(math.nan, math.nan, False, math.inf, False)
        error = self.bias + self.rng.normal(0.0, self.config['sigma_m'], 2)
        multipath = self.jump_left_s > 0.0
        if multipath:
            error = error + self.jump
        lat, lon = reference.to_latlon(x + float(error[0]), y + float(error[1]))
        sigma = math.hypot(self.config['sigma_m'], self.config['bias_sigma_m'])
        return GpsFix(lat, lon, True, sigma, multipath)
