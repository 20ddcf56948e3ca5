"""A* on one floor plan in metres: ends snapped to free space, paths as polylines of cell centres."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from intentionnet_planner.search.grid_astar import GridPlanner, PlanningError


class FloorPlanSearch:
    """Shortest paths on a floor plan's inflated free space (OccupancyMap.planning_free)."""

    def __init__(self, grid, snap_distance_m: float, centre_clearance_m: float = 0.0):
        self.grid = grid
        self.snap_distance_m = snap_distance_m
        self.centre_clearance_m = centre_clearance_m
        self.planner = GridPlanner(np.asarray(grid.planning_free, dtype=bool))
        self._clearance: np.ndarray | None = None

    def snap(self, xy: Sequence[float], what: str) -> tuple[int, int]:
        """The free cell of a point, or the nearest one within snap_distance_m; else a clear error."""
        x, y = float(xy[0]), float(xy[1])
        if not self.grid.contains(x, y):
            raise PlanningError(f'{what} ({x:.2f}, {y:.2f}) lies outside map "{self.grid.map_id}" '
                                f'({self.grid.width_m:.1f} x {self.grid.height_m:.1f} m from {self.grid.origin})')
        cell = self.grid.nearest_planning_cell(x, y, self.snap_distance_m)
        if cell is None:
            raise PlanningError(f'{what} ({x:.2f}, {y:.2f}) on map "{self.grid.map_id}" is in an obstacle, with no '
                                f'free space (robot radius {self.grid.robot_radius} m) within {self.snap_distance_m} m')
        return cell

    def polyline(self, cells: np.ndarray) -> np.ndarray:
        """Cell centres in map metres (N x 2)."""
        resolution = self.grid.resolution
        origin = np.asarray(self.grid.origin, dtype=float)
        return origin + (cells[:, ::-1].astype(float) + 0.5) * resolution

    def cell_paths(self, start: tuple[int, int], goals: Sequence[tuple[int, int]]) -> list[np.ndarray | None]:
        """Polylines between snapped cells (None where unreachable), sharing one A* frontier, centred when asked."""
        return [None if cells is None else self.centred(self.polyline(cells))
                for cells in self.planner.paths_from(start, goals)]

    def centred(self, polyline: np.ndarray) -> np.ndarray:
        """The path pulled towards corridor centres up to centre_clearance_m (unchanged at 0)."""
        from intentionnet_planner.search.centring import centred_path

        if self.centre_clearance_m <= 0.0:
            return polyline
        if self._clearance is None:
            self._clearance = self.grid.clearance()
        return centred_path(polyline, self._clearance, self.grid.resolution, self.grid.origin,
                            self.centre_clearance_m)

    def paths(self, start_xy: Sequence[float], goals_xy: Sequence[Sequence[float]], what: str = 'start',
              goal_names: Sequence[str] | None = None) -> list[np.ndarray | None]:
        """Polylines from one point to each goal (None where unreachable), sharing one A* frontier."""
        names = goal_names or (['goal'] if len(goals_xy) == 1 else [f'goal {i}' for i in range(len(goals_xy))])
        start = self.snap(start_xy, what)
        goals = [self.snap(goal, name) for goal, name in zip(goals_xy, names, strict=True)]
        return self.cell_paths(start, goals)
