"""Intra-map edges: grid A* distances between the Exits of one floor plan (the planner's own A*)."""

from __future__ import annotations

import math

from intentionnet_planner.maplite.occupancy import OccupancyMap


def exit_distances(grid: OccupancyMap, cells: dict[str, tuple[int, int]]) -> dict[tuple[str, str], float]:
    """Metres of the shortest A* path on the inflated grid for every pair of Exits (inf: unreachable)."""
    from intentionnet_planner.search.grid_astar import GridPlanner, path_length

    planner = GridPlanner(grid.planning_free)
    names = sorted(cells)
    distances: dict[tuple[str, str], float] = {}
    for i, source in enumerate(names[:-1]):
        targets = names[i + 1:]
        for target, path in zip(targets, planner.paths_from(cells[source], [cells[t] for t in targets]), strict=True):
            distances[source, target] = math.inf if path is None else path_length(path) * grid.resolution
    return distances


def reachable_groups(names: list[str], distances: dict[tuple[str, str], float]) -> list[list[str]]:
    """Exits grouped by mutual reachability (one group when the map is connected)."""
    groups: list[list[str]] = []
    for name in sorted(names):
        for group in groups:
            pair = tuple(sorted((group[0], name)))
            if math.isfinite(distances.get(pair, math.inf)):
                group.append(name)
                break
        else:
            groups.append([name])
    return groups
