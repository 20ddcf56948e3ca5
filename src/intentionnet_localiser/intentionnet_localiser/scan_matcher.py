"""Scan-to-floor-plan matching: a 2D scan aligned on the layer's occupancy map corrects drifting odometry indoors.

The map's walls become a signed distance field (metres to the nearest wall surface, negative inside walls). A
Gauss-Newton step moves the pose so that the scan's endpoints lie on wall surfaces, against a prior that holds the
pose where odometry put it: along a featureless corridor the scan says nothing about the along-track position, and
the prior keeps it there instead of letting it slide. Endpoints far from any wall (people, boxes, furniture the plan
does not show) are left out, and a match with too few endpoints left or a correction larger than the prior allows is
refused, so a bad scan never moves the pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from intentionnet_common.geometry import Pose2D, wrap_angle


class GridLike(Protocol):
    """What the matcher needs of an OccupancyMap: row 0 at the bottom (+y), col with +x."""

    resolution: float
    origin: tuple[float, float]
    free: np.ndarray
    unknown: np.ndarray


@dataclass(frozen=True)
class ScanMatchConfig:
    """Tuning of the matcher; the defaults suit a 270-beam, 12 m scan on a 0.05-0.1 m floor plan."""

    beam_stride: int = 3              # match every n-th beam
    max_range_m: float = 10.0         # longer returns are not matched (grazing, far walls off the crop)
    capture_m: float = 0.6            # the first half of the iterations match endpoints this far from a wall ...
    inlier_m: float = 0.2             # ... the second half only these (people, boxes, furniture stay out)
    hit_std_m: float = 0.05           # how far an endpoint lies off the wall it hit (map cells, range noise)
    prior_xy_std_m: float = 0.2       # how far odometry may be off between two matches
    prior_yaw_std_rad: float = 0.03
    iterations: int = 8
    min_inliers: int = 20             # fewer matched endpoints: the match is refused
    max_correction_m: float = 0.05    # a match may move the pose this far right after the last one ...
    correction_per_m: float = 0.05    # ... and this much more per metre walked since (odometry's error): a larger
    max_correction_rad: float = 0.02  # jump is a wrong match (furniture taken for a wall, a look-alike corridor)
    correction_rad_per_m: float = 0.01


@dataclass(frozen=True)
class ScanMatch:
    """The matched pose, how many endpoints it rests on, and whether it was accepted."""

    pose: Pose2D
    inliers: int
    accepted: bool
    reason: str = ''


class WallDistanceField:
    """Signed metres to the nearest wall surface at any world point (bilinear, with its gradient); the edge of
    unmapped (unknown) cells counts as a wall, as the plan's free space ends there."""

    def __init__(self, grid: GridLike):
        from scipy.ndimage import distance_transform_edt

        if grid.free.shape != grid.unknown.shape or grid.free.ndim != 2:
            raise ValueError(f'occupancy grid: free {grid.free.shape} and unknown {grid.unknown.shape} must be the '
                             'same 2D shape')
        occupied = ~(grid.free & ~grid.unknown)       # the plan's free space ends at a wall or where it is unmapped
        if not occupied.any():
            raise ValueError('occupancy grid has no occupied or unknown cell: there is no wall to match a scan '
                             'against')
        outside = distance_transform_edt(~occupied) - 0.5      # cells from a free centre to the wall's surface
        inside = distance_transform_edt(occupied) - 0.5        # cells from a wall centre to the surface
        self.distance = np.where(occupied, -inside, outside) * grid.resolution
        self.resolution = float(grid.resolution)
        self.origin = (float(grid.origin[0]), float(grid.origin[1]))

    def __call__(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(distance, gradient, on the map) at N world points; off the map the distance is +inf."""
        col = (xy[:, 0] - self.origin[0]) / self.resolution - 0.5
        row = (xy[:, 1] - self.origin[1]) / self.resolution - 0.5
        rows, cols = self.distance.shape
        inside = (row >= 0) & (row < rows - 1) & (col >= 0) & (col < cols - 1)
        r0 = np.clip(np.floor(row).astype(np.int64), 0, rows - 2)
        c0 = np.clip(np.floor(col).astype(np.int64), 0, cols - 2)
        fr, fc = row - r0, col - c0
        d00, d01 = self.distance[r0, c0], self.distance[r0, c0 + 1]
        d10, d11 = self.distance[r0 + 1, c0], self.distance[r0 + 1, c0 + 1]
        value = (d00 * (1 - fr) * (1 - fc) + d01 * (1 - fr) * fc + d10 * fr * (1 - fc) + d11 * fr * fc)
        d_col = ((d01 - d00) * (1 - fr) + (d11 - d10) * fr) / self.resolution
        d_row = ((d10 - d00) * (1 - fc) + (d11 - d01) * fc) / self.resolution
        return np.where(inside, value, np.inf), np.stack([d_col, d_row], axis=1), inside


def scan_points(angles: np.ndarray, ranges: np.ndarray, config: ScanMatchConfig) -> np.ndarray:
    """The matched beams' endpoints in the sensor (= base_link) frame, x forward, y left."""
    angles, ranges = np.asarray(angles, float)[::config.beam_stride], np.asarray(ranges, float)[::config.beam_stride]
    usable = np.isfinite(ranges) & (ranges <= config.max_range_m)
    return np.column_stack([ranges[usable] * np.cos(angles[usable]), ranges[usable] * np.sin(angles[usable])])


def match_scan(field: WallDistanceField, prior: Pose2D, points: np.ndarray,
               config: ScanMatchConfig = ScanMatchConfig(), travelled_m: float = 0.0) -> ScanMatch:
    """The pose near PRIOR that lays POINTS (base_link frame) best on the map's walls, or PRIOR if refused
    (TRAVELLED_M: metres walked on odometry since the last accepted match, which bound how far off PRIOR can be)."""
    state = np.array([prior.x, prior.y, prior.yaw])
    prior_info = np.diag([config.prior_xy_std_m ** -2] * 2 + [config.prior_yaw_std_rad ** -2])
    inliers = np.zeros(len(points), bool)
    for iteration in range(config.iterations):
        c, s = math.cos(state[2]), math.sin(state[2])
        world = state[:2] + points @ np.array([[c, s], [-s, c]])
        distance, gradient, _ = field(world)
        gate = config.capture_m if iteration < config.iterations // 2 else config.inlier_m
        inliers = np.abs(distance) <= gate
        if inliers.sum() < config.min_inliers:
            break
        dx, dy = points[inliers, 0], points[inliers, 1]
        jacobian = np.column_stack([gradient[inliers], gradient[inliers, 0] * (-s * dx - c * dy)
                                    + gradient[inliers, 1] * (c * dx - s * dy)])
        # Cauchy weights: an endpoint a few hit sigmas off its wall (a chair beside it) barely pulls.
        weight = 1.0 / (1.0 + (distance[inliers] / (2.0 * config.hit_std_m)) ** 2) / config.hit_std_m ** 2
        offset = state - [prior.x, prior.y, prior.yaw]
        offset[2] = wrap_angle(offset[2])
        hessian = jacobian.T @ (jacobian * weight[:, None]) + prior_info
        slope = jacobian.T @ (distance[inliers] * weight) + prior_info @ offset
        step = np.linalg.solve(hessian, -slope)
        state = state + step
    matched = Pose2D(float(state[0]), float(state[1]), wrap_angle(float(state[2])))
    count = int(inliers.sum())
    if count < config.min_inliers:
        return ScanMatch(prior, count, False, f'{count} endpoints on walls, fewer than {config.min_inliers}')
    jump, turn = math.hypot(matched.x - prior.x, matched.y - prior.y), abs(wrap_angle(matched.yaw - prior.yaw))
    max_jump = config.max_correction_m + config.correction_per_m * travelled_m
    max_turn = config.max_correction_rad + config.correction_rad_per_m * travelled_m
    if jump > max_jump or turn > max_turn:
        return ScanMatch(prior, count, False, f'correction {jump:.2f} m, {turn:.3f} rad is beyond the limits '
                                              f'({max_jump:.2f} m, {max_turn:.3f} rad after {travelled_m:.1f} m)')
    return ScanMatch(matched, count, True)
