"""Collision and ray casting on occupancy grids: exact for thin walls, cheaper than mesh convex hulls."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class CollisionGrid:
    """Blocked cells of one layer (row 0 at the bottom); points off the grid count as blocked unless told otherwise."""

    origin: tuple[float, float]
    resolution: float
    blocked: np.ndarray
    outside_blocked: bool = True

    def cells(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Row, column and on-grid mask of points (N x 2) in the layer frame."""
        cols = np.floor((points[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        rows = np.floor((points[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        inside = (rows >= 0) & (rows < self.blocked.shape[0]) & (cols >= 0) & (cols < self.blocked.shape[1])
        return rows, cols, inside

    def hits(self, points: np.ndarray) -> np.ndarray:
        """Which points (N x 2, layer frame) lie on a blocked cell."""
        rows, cols, inside = self.cells(points)
        result = np.full(len(points), self.outside_blocked)
        result[inside] = self.blocked[rows[inside], cols[inside]]
        return result


def footprint_points(length: float, width: float, spacing: float) -> np.ndarray:
    """A lattice covering the robot's rectangle (body frame, centred), edges included."""
    xs = np.linspace(-length / 2, length / 2, max(2, int(np.ceil(length / spacing)) + 1))
    ys = np.linspace(-width / 2, width / 2, max(2, int(np.ceil(width / spacing)) + 1))
    grid_x, grid_y = np.meshgrid(xs, ys)
    return np.column_stack([grid_x.ravel(), grid_y.ravel()])


def transform_points(points: np.ndarray, x: float, y: float, yaw: float) -> np.ndarray:
    """Body-frame points (N x 2) into the frame where the body sits at (x, y, yaw)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([x + c * points[:, 0] - s * points[:, 1], y + s * points[:, 0] + c * points[:, 1]])


def cast_rays(grid: CollisionGrid, x: float, y: float, angles: np.ndarray, max_range: float,
              step: float | None = None) -> np.ndarray:
    """Distance to the first blocked cell along each ray (inf when none within max_range)."""
    step = step or grid.resolution / 2
    distances = np.arange(step, max_range + step / 2, step)
    directions = np.column_stack([np.cos(angles), np.sin(angles)])
    samples = np.array([x, y]) + directions[:, None, :] * distances[None, :, None]
    hit = grid.hits(samples.reshape(-1, 2)).reshape(len(angles), len(distances))
    first = np.argmax(hit, axis=1)
    return np.where(hit.any(axis=1), distances[first], np.inf)
