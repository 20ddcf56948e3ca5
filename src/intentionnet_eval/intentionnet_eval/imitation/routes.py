"""Routes an operator would give: chained A* legs through random waypoints, kept off the walls, with turns.

Legs are planned on the cells where a Spot has comfortable clearance, never double back at a
waypoint and barely overlap earlier legs; the polyline is then relaxed towards corridor centres
(an elastic band on the clearance field) so pure pursuit on it stays clear of corners.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from intentionnet_planner.search.centring import clearance_at, relax
from intentionnet_planner.search.config import PlannerConfig

CENTRE_CLEARANCE_M = PlannerConfig.centre_clearance_m   # as the planner node centres the routes it gives
TURN_MIN_DEG = 40.0


class RouteError(RuntimeError):
    """No route with the asked-for length and turns could be found on a world."""


@dataclass(frozen=True)
class RoutePlan:
    """A route on one world: the polyline in map metres, its length and how many turns it has."""

    world: str
    polyline: np.ndarray
    length_m: float
    turns: int

    def to_json(self) -> dict:
        """JSON-ready form for reports and episode metadata."""
        return {'world': self.world, 'length_m': round(self.length_m, 2), 'turns': self.turns,
                'polyline': np.round(self.polyline[::4], 2).tolist()}


def polyline_length(polyline: np.ndarray) -> float:
    """Length in metres."""
    return float(np.linalg.norm(np.diff(polyline, axis=0), axis=1).sum()) if len(polyline) > 1 else 0.0


def count_turns(polyline: np.ndarray, tolerance_m: float = 0.6, min_deg: float = TURN_MIN_DEG) -> int:
    """Corners of the Ramer-Douglas-Peucker simplified route that turn by more than min_deg."""
    from skimage.measure import approximate_polygon

    corners = approximate_polygon(np.asarray(polyline, float), tolerance_m)
    if len(corners) < 3:
        return 0
    headings = np.arctan2(*np.diff(corners, axis=0).T[::-1])
    change = np.abs((np.diff(headings) + math.pi) % (2 * math.pi) - math.pi)
    return int((np.degrees(change) > min_deg).sum())


class RouteSampler:
    """Draws routes on one world; built once per world because the clearance field and graph are reused."""

    def __init__(self, grid, min_clearance_m: float = 0.5):
        from scipy.ndimage import label

        from intentionnet_planner.search.grid_astar import GridPlanner

        self.grid = grid
        self.clearance = grid.clearance()
        comfortable = self.clearance >= min_clearance_m
        labels, count = label(comfortable, structure=np.ones((3, 3)))
        if count == 0:
            raise RouteError(f'{grid.map_id}: no cell has {min_clearance_m} m of clearance for a Spot')
        largest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
        self.drivable = labels == largest
        self._cells = np.argwhere(self.drivable & (self.clearance >= min_clearance_m + 0.2))
        if len(self._cells) == 0:
            self._cells = np.argwhere(self.drivable)
        self._planner = GridPlanner(self.drivable)

    def sample(self, rng: np.random.Generator, min_length_m: float, max_length_m: float,
               min_turns: int = 0, tries: int = 200) -> RoutePlan:
        """A route between the length bounds with at least min_turns turns; RouteError after `tries` draws."""
        for _ in range(tries):
            polyline = self._chain_legs(rng, min_length_m, max_length_m)
            if polyline is None:
                continue
            polyline = self.relax(polyline)
            length = polyline_length(polyline)
            turns = count_turns(polyline)
            if min_length_m <= length <= max_length_m and turns >= min_turns:
                return RoutePlan(self.grid.map_id, polyline, length, turns)
        raise RouteError(f'{self.grid.map_id}: no route of {min_length_m:.0f}-{max_length_m:.0f} m with '
                         f'{min_turns}+ turns in {tries} tries (world too small or too open?)')

    def route_between(self, start_xy: tuple[float, float], goal_xy: tuple[float, float],
                      snap_m: float = 1.5) -> np.ndarray | None:
        """A relaxed A* route from a point (snapped to the nearest drivable cell within snap_m) to the goal, as the
        planner replans from the believed pose; None when the point is nowhere near the drivable space."""
        from intentionnet_planner.maplite.occupancy import nearest_cell

        reach = snap_m / self.grid.resolution
        start = nearest_cell(self.drivable, self.grid.world_to_cell(*start_xy), reach)
        goal = nearest_cell(self.drivable, self.grid.world_to_cell(*goal_xy), reach)
        if start is None or goal is None:
            return None
        cells = self._planner.paths_from(start, [goal])[0]
        if cells is None or len(cells) < 2:
            return None
        return self.relax(self._to_metres(cells))

    def _chain_legs(self, rng: np.random.Generator, min_length_m: float, max_length_m: float) -> np.ndarray | None:
        """Chain A* legs from a random start until the route is long enough; None on a dead end."""
        start = self._cells[rng.integers(len(self._cells))]
        route = [self._to_metres(start[None])]
        length = 0.0
        target = rng.uniform(min_length_m, max_length_m)
        while length < target:
            leg = self._next_leg(rng, route, max_length_m - length)
            if leg is None:
                return None if length < min_length_m else np.concatenate(route)
            route.append(leg[1:])
            length += polyline_length(leg)
        return np.concatenate(route)

    def _next_leg(self, rng: np.random.Generator, route: list[np.ndarray], budget_m: float) -> np.ndarray | None:
        """The first of several random candidate legs that neither doubles back nor retraces the route."""
        here = route[-1][-1]
        here_cell = self.grid.world_to_cell(*here)
        candidates = self._cells[rng.choice(len(self._cells), size=min(12, len(self._cells)), replace=False)]
        so_far = np.concatenate(route)
        for cells in self._planner.paths_from(here_cell, [tuple(c) for c in candidates]):
            if cells is None or len(cells) < 20:
                continue
            leg = self._to_metres(cells)
            length = polyline_length(leg)
            if length > budget_m or length < 6.0:
                continue
            if len(so_far) > 1 and (self._doubles_back(so_far, leg, self.grid.resolution)
                                    or self._retraces(so_far, leg)):
                continue
            return leg
        return None

    def _to_metres(self, cells: np.ndarray) -> np.ndarray:
        """Cell centres of (row, col) cells as (x, y) metres."""
        res, (x0, y0) = self.grid.resolution, self.grid.origin
        return np.stack([x0 + (cells[:, 1] + 0.5) * res, y0 + (cells[:, 0] + 0.5) * res], axis=1)

    @staticmethod
    def _doubles_back(so_far: np.ndarray, leg: np.ndarray, resolution: float, look_m: float = 3.0) -> bool:
        """Whether the leg leaves the waypoint in roughly the direction the route arrived from."""
        look = int(look_m / resolution)
        arrive = so_far[-1] - so_far[max(0, len(so_far) - 1 - look)]
        depart = leg[min(len(leg) - 1, look)] - leg[0]
        norms = np.linalg.norm(arrive) * np.linalg.norm(depart)
        return norms > 1e-9 and float(arrive @ depart) / norms < math.cos(math.radians(110))

    @staticmethod
    def _retraces(so_far: np.ndarray, leg: np.ndarray, radius_m: float = 1.0) -> bool:
        """Whether more than a sixth of the leg runs over the route already driven."""
        from scipy.spatial import cKDTree

        distances, _ = cKDTree(so_far[:-30] if len(so_far) > 40 else so_far[:1]).query(leg[len(leg) // 10:])
        return bool(np.mean(distances < radius_m) > 1 / 6)

    def relax(self, polyline: np.ndarray) -> np.ndarray:
        """Pull the route towards corridor centres and round its staircase corners (ends stay put)."""
        return relax(polyline, self.clearance, self.grid.resolution, self.grid.origin, CENTRE_CLEARANCE_M)

    def clearance_at(self, points: np.ndarray) -> np.ndarray:
        """Clearance (m) at points, by nearest cell; zero off the grid."""
        return clearance_at(points, self.clearance, self.grid.resolution, self.grid.origin)
