"""Routes on one floor plan through an operator's waypoints, as the planner would give them."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

import numpy as np


def plan_through(grid, waypoints: Sequence[tuple[float, float]], planner_config,
                 snap_distance_m: float = 1.5) -> np.ndarray:
    """A* legs between consecutive waypoints, centred as the planner node centres them, joined into one polyline."""
    from intentionnet_planner.search.floor_plan import FloorPlanSearch
    from intentionnet_planner.search.grid_astar import PlanningError

    search = FloorPlanSearch(grid, snap_distance_m, planner_config.centre_clearance_m)
    pieces = []
    for index, (start, goal) in enumerate(pairwise(waypoints)):
        path = search.paths(start, [goal], what=f'waypoint {index}', goal_names=[f'waypoint {index + 1}'])[0]
        if path is None:
            raise PlanningError(f'map "{grid.map_id}": no path from waypoint {index} {tuple(start)} '
                                f'to waypoint {index + 1} {tuple(goal)}')
        pieces.append(path if not pieces else path[1:])
    return smooth(np.concatenate(pieces))


def smooth(polyline: np.ndarray, spacing_m: float = 0.2, window_m: float = 1.2) -> np.ndarray:
    """Resample and average over a short window, so the grid's staircase does not read as steering (ends kept)."""
    polyline = np.asarray(polyline, float)
    steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    if s[-1] <= spacing_m:
        return polyline
    samples = np.append(np.arange(0.0, s[-1], spacing_m), s[-1])
    points = np.column_stack([np.interp(samples, s, polyline[:, 0]), np.interp(samples, s, polyline[:, 1])])
    half = max(1, round(window_m / spacing_m / 2))
    padded = np.concatenate([np.repeat(points[:1], half, axis=0), points, np.repeat(points[-1:], half, axis=0)])
    kernel = np.ones(2 * half + 1) / (2 * half + 1)
    averaged = np.column_stack([np.convolve(padded[:, i], kernel, mode='valid') for i in range(2)])
    averaged[0], averaged[-1] = points[0], points[-1]
    return averaged


def single_layer_route(layer: str, polyline: np.ndarray, planner_config):
    """The planner's Route (legs, DLM intentions, stop at the end) of a path on one layer."""
    from intentionnet_planner.search.route import RouteSegment, assemble_route

    return assemble_route([RouteSegment(layer, 'intra', np.asarray(polyline, float))], planner_config)


def polyline_length(polyline: np.ndarray) -> float:
    """Length in metres."""
    return float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum()) if len(polyline) > 1 else 0.0
