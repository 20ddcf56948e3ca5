"""Following a metric polyline: monotone progress, a lookahead target, arrival and acceleration-limited commands."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from intentionnet_common.geometry import Pose2D


@dataclass(frozen=True)
class VelocityLimits:
    """What the robot can do: speeds and accelerations (m/s, rad/s, m/s², rad/s²)."""

    max_linear_mps: float = 1.0
    min_linear_mps: float = 0.0
    max_angular_radps: float = 1.0
    max_linear_accel: float = 1.0
    max_angular_accel: float = 2.0

    def ramp(self, previous: tuple[float, float], target: tuple[float, float], dt: float) -> tuple[float, float]:
        """The command closest to `target` that respects the speed and acceleration limits from `previous`."""
        linear = float(np.clip(target[0], self.min_linear_mps, self.max_linear_mps))
        angular = float(np.clip(target[1], -self.max_angular_radps, self.max_angular_radps))
        dv, dw = self.max_linear_accel * dt, self.max_angular_accel * dt
        linear = float(np.clip(linear, previous[0] - dv, previous[0] + dv))
        angular = float(np.clip(angular, previous[1] - dw, previous[1] + dw))
        return linear, angular


class PathFollower:
    """Where the robot is along a path: progress only moves forward, within a search window, so loops do not jump."""

    def __init__(self, polyline: np.ndarray, search_window_m: float = 4.0):
        path = np.asarray(polyline, dtype=float)
        if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
            raise ValueError(f'a path needs at least two (x, y) points, got an array of shape {path.shape}')
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        keep = np.concatenate([[True], steps > 1e-9])
        self.path = path[keep]
        if len(self.path) < 2:
            raise ValueError('a path needs two distinct points')
        self.cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.path, axis=0), axis=1))])
        self.length_m = float(self.cumulative[-1])
        self.search_window_m = search_window_m
        self.progress_m = 0.0

    def point_at(self, s: float) -> np.ndarray:
        """The path point `s` metres from the start (clamped to the ends)."""
        s = min(max(s, 0.0), self.length_m)
        return np.array([np.interp(s, self.cumulative, self.path[:, 0]),
                         np.interp(s, self.cumulative, self.path[:, 1])])

    def heading_at(self, s: float) -> float:
        """Direction of the path at arc length `s`."""
        index = int(np.clip(np.searchsorted(self.cumulative, s, side='right') - 1, 0, len(self.path) - 2))
        dx, dy = self.path[index + 1] - self.path[index]
        return math.atan2(dy, dx)

    def update(self, x: float, y: float) -> float:
        """Advance the progress to the nearest path point within the window ahead; return the cross-track distance."""
        here = np.array([x, y])
        start, segment = self.path[:-1], np.diff(self.path, axis=0)
        lengths_sq = (segment ** 2).sum(axis=1)
        t = np.clip(((here - start) * segment).sum(axis=1) / lengths_sq, 0.0, 1.0)
        s = self.cumulative[:-1] + t * np.sqrt(lengths_sq)
        distance = np.linalg.norm(start + segment * t[:, None] - here, axis=1)
        window = (s >= self.progress_m - 0.5) & (s <= self.progress_m + self.search_window_m)
        if not window.any():
            window = np.ones_like(window)
        best = int(np.flatnonzero(window)[np.argmin(distance[window])])
        self.progress_m = max(self.progress_m, float(s[best]))
        return float(distance[best])

    def relocate(self, x: float, y: float) -> None:
        """Set the progress to the nearest point of the whole path (after the robot was moved by hand)."""
        self.progress_m = 0.0
        window, self.search_window_m = self.search_window_m, self.length_m
        self.update(x, y)
        self.search_window_m = window

    def lookahead(self, distance_m: float) -> np.ndarray:
        """The target point `distance_m` ahead of the current progress."""
        return self.point_at(self.progress_m + distance_m)

    def arrived(self, x: float, y: float, tolerance_m: float) -> bool:
        """At the end of the path (progress there and within tolerance of the last point)."""
        near_end = self.length_m - self.progress_m <= tolerance_m
        return bool(near_end and np.hypot(*(self.path[-1] - [x, y])) <= tolerance_m)


class PathController:
    """What both baselines share: the path being followed, the last command, arrival and reset."""

    def __init__(self, limits: VelocityLimits | None, goal_tolerance_m: float):
        self.limits = limits or VelocityLimits()
        self.goal_tolerance_m = goal_tolerance_m
        self.follower: PathFollower | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the last command and start the path again (a new run or a teleport)."""
        self.command = (0.0, 0.0)
        if self.follower is not None:
            self.follower.progress_m = 0.0

    def set_path(self, polyline: np.ndarray) -> None:
        """Follow a new path from its start."""
        self.follower = PathFollower(polyline)
        self.reset()

    def arrived(self, pose: Pose2D) -> bool:
        """At the end of the current path."""
        return self.follower is not None and self.follower.arrived(pose.x, pose.y, self.goal_tolerance_m)


def to_body(pose: Pose2D, points: np.ndarray) -> np.ndarray:
    """World points (N x 2) in the robot's body frame (x forward, y left)."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    delta = np.asarray(points, float) - [pose.x, pose.y]
    return np.stack([c * delta[..., 0] + s * delta[..., 1], -s * delta[..., 0] + c * delta[..., 1]], axis=-1)
