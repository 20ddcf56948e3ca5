"""When a human would step in: a collision or being stuck, then a reset onto the planned path (section 6)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from intentionnet_common.geometry import Pose2D, wrap_angle


@dataclass(frozen=True)
class InterventionPolicy:
    """The paper's rule: intervene on a collision, or after `stuck_time_s` without moving (turning on the spot by
    `stuck_turn_rad` is moving: the planner tells a robot facing away to turn round); optionally also when the
    robot is lost (see ProgressWatch), and is then led `lost_resume_ahead_m` on. The goal counts as reached within
    `goal_tolerance_m` of it (see `reached`), by the demo's operator and by the evaluation alike. An operator called
    back to the same spot again and again carries the robot further past it each time (up to lost_resume_ahead_m)."""

    stuck_time_s: float = 5.0
    stuck_radius_m: float = 0.3
    resume_ahead_m: float = 0.5
    progress_window_m: float = 15.0
    stuck_turn_rad: float = 0.5
    repeat_within_m: float = 3.0      # a reset this near (along the route) where the last one set the robot down
    #                                   is the same trouble spot: the operator sets it down twice as far on again
    lost_time_s: float = 0.0          # 0: moving without getting closer to the goal is never an intervention
    lost_progress_m: float = 2.0
    lost_resume_ahead_m: float = 5.0
    goal_tolerance_m: float = 2.0     # the planner says stop within 1 m of it by the believed pose, which drifts

    @classmethod
    def from_mapping(cls, section: Mapping[str, Any]) -> InterventionPolicy:
        """The rule's settings a config section names (the others keep their defaults)."""
        return cls(**{f.name: section[f.name] for f in fields(cls) if f.name in section})

    def resume_ahead(self, lost: bool) -> float:
        """How far on along the route the robot is put back: past where it wandered when it was lost."""
        return self.lost_resume_ahead_m if lost else self.resume_ahead_m


def reached(here: tuple[float, float], goal: tuple[float, float], tolerance_m: float, grid=None) -> bool:
    """Whether an operator would call the goal reached: within tolerance and, given the walls' grid (an
    OccupancyMap), in sight of it: a room beside the goal's corridor is not the goal."""
    if math.hypot(here[0] - goal[0], here[1] - goal[1]) > tolerance_m:
        return False
    return grid is None or grid.line_of_sight(here, goal)


class RouteProgress:
    """How far along a path a point has come: the nearest path point, never behind the progress made and at most
    `window_m` ahead of it, so a later stretch that passes close by cannot capture it."""

    def __init__(self, path_xy: np.ndarray, window_m: float = 15.0):
        path = np.asarray(path_xy, dtype=float)
        if path.ndim != 2 or len(path) < 2:
            raise ValueError('the planned path needs at least two points to intervene onto')
        self.path = path
        self.window_m = window_m
        self.cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        self.s = 0.0

    @property
    def length_m(self) -> float:
        """Path length."""
        return float(self.cumulative[-1])

    def nearest(self, here: np.ndarray) -> float:
        """Arc length of the closest path point within the window (the progress is left as it is)."""
        start, segment = self.path[:-1], np.diff(self.path, axis=0)
        lengths_sq = np.maximum((segment ** 2).sum(axis=1), 1e-12)
        t = np.clip(((here - start) * segment).sum(axis=1) / lengths_sq, 0.0, 1.0)
        arclength = self.cumulative[:-1] + t * np.sqrt(lengths_sq)
        lo, hi = self.s, self.s + self.window_m
        in_window = (self.cumulative[1:] >= lo) & (self.cumulative[:-1] <= hi)
        distance = np.where(in_window, np.linalg.norm(start + segment * t[:, None] - here, axis=1), np.inf)
        best = int(np.argmin(distance))
        return float(np.clip(arclength[best], lo, hi))

    def update(self, here: np.ndarray) -> float:
        """Move the progress to the closest point within the window."""
        self.s = self.nearest(here)
        return self.s

    def pose_at(self, s: float) -> Pose2D:
        """The path point at arc length s (clamped to the ends), facing along the path."""
        s = float(np.clip(s, 0.0, self.length_m))
        index = int(np.clip(np.searchsorted(self.cumulative, s) - 1, 0, len(self.path) - 2))
        start, end = self.path[index], self.path[index + 1]
        length = max(self.cumulative[index + 1] - self.cumulative[index], 1e-9)
        point = start + (end - start) * (s - self.cumulative[index]) / length
        return Pose2D(float(point[0]), float(point[1]), float(np.arctan2(*(end - start)[::-1])))

    def remainder(self, s: float) -> np.ndarray:
        """The path from arc length s to its end."""
        point = self.pose_at(s)
        return np.vstack([[point.x, point.y], self.path[self.cumulative > s]])


class InterventionMonitor:
    """Watches the true pose; says when to intervene and where to put the robot back."""

    def __init__(self, planned_xy: np.ndarray, policy: InterventionPolicy | None = None):
        self.policy = policy or InterventionPolicy()
        self.count = 0
        self._anchor: tuple[float, np.ndarray, float] | None = None   # since when, where and facing which way
        self._last_reset: tuple[float, int] | None = None              # set down where along it, how many in a row
        self.last_resume_ahead_m = self.policy.resume_ahead_m
        self.follow(planned_xy)

    def follow(self, planned_xy: np.ndarray) -> None:
        """Watch against a new planned path (a replan); the count and the stuck clock go on."""
        self.route = RouteProgress(planned_xy, self.policy.progress_window_m)
        self._last_reset = None   # distances along the old path mean nothing on the new one

    @property
    def path(self) -> np.ndarray:
        """The planned path watched against."""
        return self.route.path

    def update(self, time_s: float, pose: Pose2D, collided: bool, lost: bool = False) -> Pose2D | None:
        """Return the reset pose when an intervention is due (`lost`: a ProgressWatch says so), else None."""
        here = np.array([pose.x, pose.y])
        self.route.update(here)
        if (self._anchor is None or np.linalg.norm(here - self._anchor[1]) > self.policy.stuck_radius_m
                or abs(wrap_angle(pose.yaw - self._anchor[2])) > self.policy.stuck_turn_rad):
            self._anchor = (time_s, here, pose.yaw)
        stuck = time_s - self._anchor[0] >= self.policy.stuck_time_s
        if not (collided or stuck or lost):
            return None
        self.count += 1
        self._anchor = None
        self.last_resume_ahead_m = self._resume_ahead(self.route.s, lost)
        return self.reset_pose(here, self.last_resume_ahead_m)

    def _resume_ahead(self, s: float, lost: bool) -> float:
        """The rule's distance on, doubled for every reset in a row near where the robot was last set down, up to
        lost_resume_ahead_m."""
        base = self.policy.resume_ahead(lost)
        again = self._last_reset is not None and abs(s - self._last_reset[0]) <= self.policy.repeat_within_m
        streak = self._last_reset[1] + 1 if again else 0
        ahead = max(base, min(base * 2.0 ** streak, self.policy.lost_resume_ahead_m))
        self._last_reset = (s + ahead, streak)
        return ahead

    def reset_pose(self, here: np.ndarray, ahead_m: float | None = None) -> Pose2D:
        """The nearest point of the planned path (a little ahead of the progress made), facing along it."""
        ahead = self.policy.resume_ahead_m if ahead_m is None else ahead_m
        self.route.s = min(self.route.nearest(here) + ahead, self.route.length_m)
        return self.route.pose_at(self.route.s)


class ProgressWatch:
    """Moving without getting closer to the goal (circling, wandering, replanning again and again): an operator
    steps in after `lost_time_s` without `lost_progress_m` gained on the distance left, however often the route
    was replanned meanwhile."""

    def __init__(self, policy: InterventionPolicy):
        self.policy = policy
        self._mark: tuple[float, float] | None = None   # (time, distance left) when it last improved enough

    def update(self, time_s: float, distance_left_m: float | None) -> bool:
        """Whether the robot is lost now."""
        if self.policy.lost_time_s <= 0.0 or distance_left_m is None:
            return False
        if self._mark is None or distance_left_m < self._mark[1] - self.policy.lost_progress_m:
            self._mark = (time_s, distance_left_m)
        return time_s - self._mark[0] >= self.policy.lost_time_s

    def restart(self) -> None:
        """After an intervention the count starts again."""
        self._mark = None
