"""Polyline arithmetic shared by intention generation and tracking: arc length and windowed projection."""

from __future__ import annotations

import numpy as np


def drop_repeated(points: np.ndarray, min_step: float = 1e-6) -> np.ndarray:
    """Remove consecutive duplicate points, which have no direction."""
    points = np.asarray(points, dtype=float)
    if len(points) < 2:
        return points
    keep = np.concatenate([[True], np.hypot(*np.diff(points, axis=0).T) > min_step])
    return points[keep]


def arc_lengths(points: np.ndarray) -> np.ndarray:
    """Cumulative length at each vertex, starting at 0."""
    if len(points) < 2:
        return np.zeros(len(points))
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])


def project(points: np.ndarray, s_at: np.ndarray, xy: tuple[float, float],
            s_low: float = -np.inf, s_high: float = np.inf) -> tuple[float, float]:
    """(arc length, distance) of the point of the polyline nearest xy, among arc lengths in [s_low, s_high]."""
    s_low, s_high = max(s_low, 0.0), min(s_high, float(s_at[-1]))
    if len(points) < 2 or s_high <= s_low:
        s = min(max(s_low, 0.0), float(s_at[-1]))
        return s, float(np.hypot(*(point_at(points, s_at, s) - np.asarray(xy))))
    first = max(int(np.searchsorted(s_at, s_low, side='right')) - 1, 0)
    last = min(int(np.searchsorted(s_at, s_high, side='left')), len(points) - 1)
    starts, ends = points[first:last], points[first + 1:last + 1]
    s0, s1 = s_at[first:last], s_at[first + 1:last + 1]
    steps = ends - starts
    lengths = np.maximum(s1 - s0, 1e-12)
    t = ((np.asarray(xy) - starts) * steps).sum(axis=1) / lengths**2
    s = np.clip(s0 + t * lengths, np.maximum(s0, s_low), np.minimum(s1, s_high))
    nearest = starts + steps * ((s - s0) / lengths)[:, None]
    distances = np.hypot(*(nearest - np.asarray(xy)).T)
    best = int(np.argmin(distances))
    return float(s[best]), float(distances[best])


def point_at(points: np.ndarray, s_at: np.ndarray, s: float) -> np.ndarray:
    """The point at arc length s (clamped to the ends)."""
    return np.array([np.interp(s, s_at, points[:, 0]), np.interp(s, s_at, points[:, 1])])


def heading_at(points: np.ndarray, s_at: np.ndarray, s: float) -> float:
    """Direction of travel (radians) of the segment holding arc length s."""
    if len(points) < 2:
        return 0.0
    index = min(max(int(np.searchsorted(s_at, s, side='right')) - 1, 0), len(points) - 2)
    dx, dy = points[index + 1] - points[index]
    return float(np.arctan2(dy, dx))


def clip_by_arc_length(points: np.ndarray, s_at: np.ndarray, s_low: float, s_high: float) -> np.ndarray:
    """The part of the polyline between two arc lengths, with interpolated ends."""
    inside = points[(s_at > s_low) & (s_at < s_high)]
    return np.vstack([point_at(points, s_at, s_low), inside, point_at(points, s_at, s_high)])
