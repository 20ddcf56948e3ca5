"""Intra-map edges: shortest grid distances between the Exits of one floor plan."""

from __future__ import annotations

import math

import numpy as np

from intentionnet_planner.maplite.occupancy import OccupancyMap


def exit_distances(grid: OccupancyMap, cells: dict[str, tuple[int, int]]) -> dict[tuple[str, str], float]:
    """Metres of the shortest 8-connected path on the inflated grid for every pair of Exits (inf: unreachable)."""
    from skimage.graph import MCP_Geometric

    costs = np.where(grid.planning_free, 1.0, np.inf)
    names = sorted(cells)
    distances: dict[tuple[str, str], float] = {}
    for i, source in enumerate(names[:-1]):
        targets = names[i + 1:]
        search = MCP_Geometric(costs, fully_connected=True)
        cumulative, _ = search.find_costs([cells[source]], [cells[t] for t in targets], find_all_ends=True)
        for target in targets:
            value = float(cumulative[cells[target]])
            distances[source, target] = value * grid.resolution if math.isfinite(value) else math.inf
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
