"""Floor plans drawn from rectangles of free space, for intention tests without a site bundle."""

from __future__ import annotations

import numpy as np

from intentionnet_planner.maplite import OccupancyMap
from intentionnet_planner.search.config import PlannerConfig
from intentionnet_planner.search.floor_plan import FloorPlanSearch
from intentionnet_planner.search.route import Route, RouteSegment, assemble_route

RESOLUTION = 0.1


def corridor_map(rectangles: list[tuple[float, float, float, float]], size_m: float = 30.0,
                 map_id: str = 'corridors') -> OccupancyMap:
    """Free space = union of (x0, y0, x1, y1) rectangles in metres; everything else is wall."""
    cells = int(round(size_m / RESOLUTION))
    free = np.zeros((cells, cells), dtype=bool)
    for x0, y0, x1, y1 in rectangles:
        free[int(round(y0 / RESOLUTION)):int(round(y1 / RESOLUTION)),
             int(round(x0 / RESOLUTION)):int(round(x1 / RESOLUTION))] = True
    return OccupancyMap(map_id, RESOLUTION, (0.0, 0.0), free, np.zeros_like(free))


def route_on_map(grid: OccupancyMap, start: tuple[float, float], goal: tuple[float, float],
                 config: PlannerConfig | None = None) -> Route:
    """A one-map route: A* from start to goal, turned into intentions."""
    config = config or PlannerConfig()
    (polyline,) = FloorPlanSearch(grid, config.snap_distance_m).paths(start, [goal])
    assert polyline is not None, 'the corridor does not connect start and goal'
    return assemble_route([RouteSegment(grid.map_id, 'intra', polyline)], config)


def words(route: Route) -> list[str]:
    """The intention words in route order."""
    return [intention.word for intention in route.intentions]
