"""Dynamic Window Approach (Fox et al. 1997) following the planned path, avoiding what the 2D scan sees."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.baselines.path import PathController, VelocityLimits, to_body


@dataclass(frozen=True)
class DWAParams:
    """Sampling, prediction, footprint and the weights of the objective."""

    predict_time_s: float = 2.0
    sim_step_s: float = 0.2
    linear_samples: int = 7
    angular_samples: int = 15
    lookahead_m: float = 2.0
    goal_tolerance_m: float = 0.5
    footprint_length_m: float = 1.1
    footprint_width_m: float = 0.5
    safety_margin_m: float = 0.15
    obstacle_range_m: float = 4.0
    obstacle_cell_m: float = 0.1
    arc_look_m: float = 5.0
    arc_step_m: float = 0.2
    probe_speed_fraction: float = 0.25
    room_cap_m: float = 5.0
    heading_weight: float = 1.0
    path_weight: float = 0.5
    clearance_weight: float = 1.5
    velocity_weight: float = 0.5


class DWAController(PathController):
    """A controller callable: `step(pose, dt, scan)` picks the best admissible (v, w) in the dynamic window."""

    name = 'dwa'

    def __init__(self, params: DWAParams | None = None, limits: VelocityLimits | None = None):
        self.params = params or DWAParams()
        self.last_admissible = 0
        super().__init__(limits, self.params.goal_tolerance_m)

    def step(self, pose: Pose2D, dt: float, scan: tuple[np.ndarray, np.ndarray] | None = None) -> tuple[float, float]:
        """One control period: `scan` is (angles, ranges) in the body frame; no scan means no known obstacles."""
        if self.follower is None or dt <= 0.0:
            self.command = (0.0, 0.0)
            return self.command
        self.follower.update(pose.x, pose.y)
        if self.arrived(pose):
            self.command = self.limits.ramp(self.command, (0.0, 0.0), dt)
            return self.command
        obstacles = self._obstacles(scan)
        linear, angular = self._window(dt)
        poses = self._rollout(linear, angular)
        clearance = self._gaps(poses, obstacles).min(axis=1)
        free_arc = self._arc_distance(linear, angular, obstacles)
        braking = linear ** 2 / (2.0 * self.limits.max_linear_accel)
        admissible = (clearance > self._required_gap(obstacles)) & (braking < free_arc)
        self.last_admissible = int(admissible.sum())
        if not admissible.any():
            self.command = self._recover(pose, obstacles, dt)
            return self.command
        score = self._score(pose, poses, linear, free_arc)
        best = int(np.argmax(np.where(admissible, score, -np.inf)))
        self.command = (float(linear[best]), float(angular[best]))
        return self.command

    def _obstacles(self, scan: tuple[np.ndarray, np.ndarray] | None) -> np.ndarray:
        """Scan returns within range as body-frame points (N x 2)."""
        if scan is None:
            return np.zeros((0, 2))
        angles, ranges = (np.asarray(a, float) for a in scan)
        keep = np.isfinite(ranges) & (ranges > 0.0) & (ranges <= self.params.obstacle_range_m)
        points = np.stack([ranges[keep] * np.cos(angles[keep]), ranges[keep] * np.sin(angles[keep])], axis=1)
        # Close returns lie millimetres apart: one point per cell of the obstacle grid is as good and far cheaper.
        cells = np.unique(np.round(points / self.params.obstacle_cell_m).astype(np.int64), axis=0)
        return cells * self.params.obstacle_cell_m

    def _window(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Every sampled (v, w) pair reachable within one period from the last command, as flat arrays."""
        lim, (v0, w0) = self.limits, self.command
        v_low = max(lim.min_linear_mps, v0 - lim.max_linear_accel * dt)
        v_high = min(lim.max_linear_mps, v0 + lim.max_linear_accel * dt)
        w_low = max(-lim.max_angular_radps, w0 - lim.max_angular_accel * dt)
        w_high = min(lim.max_angular_radps, w0 + lim.max_angular_accel * dt)
        v = np.linspace(v_low, max(v_low, v_high), self.params.linear_samples)
        w = np.linspace(w_low, max(w_low, w_high), self.params.angular_samples)
        grid_v, grid_w = np.meshgrid(v, np.append(w, 0.0) if w_low < 0.0 < w_high else w)
        return grid_v.ravel(), grid_w.ravel()

    def _rollout(self, linear: np.ndarray, angular: np.ndarray) -> np.ndarray:
        """Body-frame poses (K x T x 3) of each constant command over the prediction horizon."""
        steps = max(1, int(round(self.params.predict_time_s / self.params.sim_step_s)))
        t = self.params.sim_step_s * np.arange(1, steps + 1)
        yaw = angular[:, None] * t[None, :]
        mid_yaw = yaw - 0.5 * angular[:, None] * self.params.sim_step_s
        x = np.cumsum(linear[:, None] * np.cos(mid_yaw) * self.params.sim_step_s, axis=1)
        y = np.cumsum(linear[:, None] * np.sin(mid_yaw) * self.params.sim_step_s, axis=1)
        return np.stack([x, y, yaw], axis=-1)

    def _gaps(self, poses: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
        """Gap between the rectangular footprint at each pose (..., 3) and the nearest obstacle point.

        Only points that can come within the safety margin are checked exactly (a k-d tree finds them);
        a pose with none nearby gets inf, which is all the comparisons against the margin need.
        """
        from scipy.spatial import cKDTree

        flat = poses.reshape(-1, 3)
        gaps = np.full(len(flat), np.inf)
        if not len(obstacles):
            return gaps.reshape(poses.shape[:-1])
        half_length, half_width = self.params.footprint_length_m / 2, self.params.footprint_width_m / 2
        reach = math.hypot(half_length, half_width) + self.params.safety_margin_m
        pairs = cKDTree(flat[:, :2]).sparse_distance_matrix(cKDTree(obstacles), reach, output_type='ndarray')
        if len(pairs):
            pose_index, point_index = pairs['i'], pairs['j']
            delta = obstacles[point_index] - flat[pose_index, :2]
            c, s = np.cos(flat[pose_index, 2]), np.sin(flat[pose_index, 2])
            along, across = c * delta[:, 0] + s * delta[:, 1], -s * delta[:, 0] + c * delta[:, 1]
            gap = np.hypot(np.maximum(np.abs(along) - half_length, 0.0), np.maximum(np.abs(across) - half_width, 0.0))
            np.minimum.at(gaps, pose_index, gap)
        return gaps.reshape(poses.shape[:-1])

    def _required_gap(self, obstacles: np.ndarray) -> float:
        """The safety margin, or less when the robot already stands closer, so that it may still back away."""
        return min(self.params.safety_margin_m, 0.9 * float(self._gaps(np.zeros((1, 3)), obstacles)[0]))

    def _arc_distance(self, linear: np.ndarray, angular: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
        """Fox's dist(v, w): how far the robot can travel along each command's circular arc before it collides."""
        look = self.params.arc_look_m
        if not len(obstacles):
            return np.full(len(linear), look)
        s = np.arange(self.params.arc_step_m, look + 1e-9, self.params.arc_step_m)
        # A command that barely moves is judged by the arc it would trace at a probing speed, so stopping
        # (or turning on the spot) in front of an obstacle does not look like a free path.
        curvature = angular / np.maximum(linear, self.params.probe_speed_fraction * self.limits.max_linear_mps)
        turn = curvature[:, None] * s[None, :]
        straight = np.abs(curvature) < 1e-6
        safe = np.where(straight, 1.0, curvature)[:, None]
        x = np.where(straight[:, None], s[None, :], np.sin(turn) / safe)
        y = np.where(straight[:, None], 0.0, (1.0 - np.cos(turn)) / safe)
        gap = self._gaps(np.stack([x, y, turn], axis=-1), obstacles)
        blocked = gap <= self.params.safety_margin_m
        first = np.argmax(blocked, axis=1)
        return np.where(blocked.any(axis=1), s[first] - self.params.arc_step_m, look)

    def _score(self, pose: Pose2D, poses: np.ndarray, linear: np.ndarray, free_arc: np.ndarray) -> np.ndarray:
        """Weighted sum of heading to the lookahead target, closeness to the path, free arc length and speed."""
        p = self.params
        target = to_body(pose, self.follower.lookahead(p.lookahead_m))
        end = poses[:, -1]
        bearing = np.arctan2(target[1] - end[:, 1], target[0] - end[:, 0]) - end[:, 2]
        heading = 1.0 - np.abs((bearing + math.pi) % (2 * math.pi) - math.pi) / math.pi
        ahead = self.follower.progress_m + np.arange(-0.5, p.lookahead_m + 1.5, 0.25)
        nearby = to_body(pose, np.array([self.follower.point_at(s) for s in ahead]))
        path_gap = np.linalg.norm(end[:, None, :2] - nearby[None], axis=2).min(axis=1)
        closeness = 1.0 - np.minimum(path_gap, 2.0) / 2.0
        room = np.minimum(free_arc, p.room_cap_m) / p.room_cap_m
        speed = linear / max(self.limits.max_linear_mps, 1e-6)
        return (p.heading_weight * heading + p.path_weight * closeness + p.clearance_weight * room
                + p.velocity_weight * speed)

    def _recover(self, pose: Pose2D, obstacles: np.ndarray, dt: float) -> tuple[float, float]:
        """Nothing admissible: turn on the spot toward the target if the swept circle is clear, else stop."""
        radius = math.hypot(self.params.footprint_length_m, self.params.footprint_width_m) / 2
        if len(obstacles) and np.linalg.norm(obstacles, axis=1).min() <= radius + self.params.safety_margin_m:
            return self.limits.ramp(self.command, (0.0, 0.0), dt)
        target = to_body(pose, self.follower.lookahead(self.params.lookahead_m))
        direction = 1.0 if target[1] >= 0 else -1.0
        return self.limits.ramp(self.command, (0.0, direction * self.limits.max_angular_radps), dt)
