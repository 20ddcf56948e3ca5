"""Floor-plan paths pulled towards corridor centres: an elastic band on the clearance field (OccupancyMap.clearance).

A* on the inflated grid runs along the inflation's edge, a hand's width from shelves and door frames. The routes the
controllers are trained and evaluated on are relaxed this way, so the planner relaxes the routes it gives them too:
an LPE image draws the route, and a network that learnt to follow centred routes follows a hugging one into the wall.
"""

from __future__ import annotations

import numpy as np

SAMPLE_SPACING_M = 0.25
RELAX_ITERATIONS = 60


def resample(polyline: np.ndarray, spacing: float = SAMPLE_SPACING_M) -> np.ndarray:
    """Points every `spacing` metres along a polyline (end point kept)."""
    polyline = np.asarray(polyline, float)
    steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    keep = np.concatenate([[True], steps > 1e-9])
    polyline, cumulative = polyline[keep], np.concatenate([[0.0], np.cumsum(steps[steps > 1e-9])])
    if len(polyline) < 2:
        return polyline
    s = np.append(np.arange(0.0, cumulative[-1], spacing), cumulative[-1])
    return np.stack([np.interp(s, cumulative, polyline[:, 0]), np.interp(s, cumulative, polyline[:, 1])], axis=1)


def relax(polyline: np.ndarray, clearance: np.ndarray, resolution: float, origin: tuple[float, float],
          wanted_clearance_m: float, iterations: int = RELAX_ITERATIONS) -> np.ndarray:
    """Pull the path towards corridor centres (up to the wanted clearance) and round its staircase corners; the ends
    stay put, so a path still starts and ends on its Exits."""
    from scipy.ndimage import map_coordinates

    points = resample(polyline)
    x0, y0 = origin
    grad_row, grad_col = np.gradient(np.minimum(clearance, wanted_clearance_m) / resolution)
    for _ in range(iterations):
        coords = np.stack([(points[:, 1] - y0) / resolution - 0.5, (points[:, 0] - x0) / resolution - 0.5])
        push = np.stack([map_coordinates(grad_col, coords, order=1), map_coordinates(grad_row, coords, order=1)], 1)
        smooth = np.zeros_like(points)
        smooth[1:-1] = 0.5 * (points[:-2] + points[2:]) - points[1:-1]
        step = 0.4 * smooth + 0.05 * push
        step[[0, -1]] = 0.0
        points = points + step
    return resample(points)


def clearance_at(points: np.ndarray, clearance: np.ndarray, resolution: float,
                 origin: tuple[float, float]) -> np.ndarray:
    """Clearance (m) at points, by nearest cell; zero off the grid."""
    x0, y0 = origin
    rows = np.floor((points[:, 1] - y0) / resolution).astype(int)
    cols = np.floor((points[:, 0] - x0) / resolution).astype(int)
    inside = (rows >= 0) & (rows < clearance.shape[0]) & (cols >= 0) & (cols < clearance.shape[1])
    out = np.zeros(len(points))
    out[inside] = clearance[rows[inside], cols[inside]]
    return out


def centred_path(polyline: np.ndarray, clearance: np.ndarray, resolution: float, origin: tuple[float, float],
                 wanted_clearance_m: float) -> np.ndarray:
    """The relaxed path, or the A* path itself where relaxing would bring it nearer an obstacle anywhere (a band
    drawn tight round an inside corner): centring may only ever add clearance."""
    if wanted_clearance_m <= 0.0 or len(polyline) < 3:
        return polyline
    relaxed = relax(polyline, clearance, resolution, origin, wanted_clearance_m)
    before = clearance_at(np.asarray(polyline, float), clearance, resolution, origin).min()
    after = clearance_at(relaxed, clearance, resolution, origin).min()
    return relaxed if after >= before - 0.5 * resolution else polyline
