"""Map-lite speed: cold vs cached load of the Northwestern OSM extract, and the intra-map graph of 10 Exits.

Baselines measured in the same run: osmnx's own unfiltered graph_from_xml (cold load); for the intra-map
distances, SciPy's csgraph Dijkstra over the full 8-connected grid graph from every Exit and scikit-image's
MCP_Geometric (both let diagonals cut corners, which the planner's A* does not).
Run: python benchmarks/bench_maplite.py [--json]
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / 'shared' / 'data'
NORTHWESTERN = DATA / 'osm' / 'northwestern_nu.osm'
WILLOW = DATA / 'occupancy' / 'willow_navigation_stage' / 'willow-full-0.05.yaml'


def timed(function, repeats: int = 1) -> tuple[float, object]:
    """Best wall time of a few runs and the last result."""
    best, result = float('inf'), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def bench_osm_load() -> dict[str, float]:
    """Cold load (filter, simplify, project, buildings) vs the cached second load, and osmnx alone."""
    import osmnx as ox

    from intentionnet_planner.maplite import cache
    from intentionnet_planner.maplite.gps_layer import load_gps_layer

    folder = Path(tempfile.mkdtemp(prefix='bench_maplite_'))
    try:
        key = cache.file_digest([NORTHWESTERN])
        raw_s, _ = timed(lambda: ox.graph_from_xml(NORTHWESTERN, simplify=True, retain_all=True))
        cold_s, layer = timed(lambda: cache.cached(folder, 'gps', key, lambda: load_gps_layer(NORTHWESTERN)))
        warm_s, _ = timed(lambda: cache.cached(folder, 'gps', key, lambda: load_gps_layer(NORTHWESTERN)), 3)
    finally:
        shutil.rmtree(folder)
    return {'osmnx_graph_from_xml_s': raw_s, 'cold_load_s': cold_s, 'cached_load_s': warm_s,
            'cold_over_cached': cold_s / warm_s, 'walk_graph_edges': layer.graph.number_of_edges()}


def _grid_graph(free: np.ndarray):
    """Sparse 8-connected graph over free cells (edge weights in cells, diagonals may cut corners)."""
    from scipy.sparse import coo_matrix

    rows, cols = free.shape
    index = np.arange(free.size).reshape(free.shape)
    sources, targets, weights = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        c0, c1 = max(0, -dc), cols - max(0, dc)
        here = (slice(0, rows - dr), slice(c0, c1))
        there = (slice(dr, rows), slice(c0 + dc, c1 + dc))
        both = free[here] & free[there]
        sources.append(index[here][both])
        targets.append(index[there][both])
        weights.append(np.full(int(both.sum()), np.hypot(dr, dc)))
    s, t, w = np.concatenate(sources), np.concatenate(targets), np.concatenate(weights)
    return coo_matrix((w, (s, t)), shape=(free.size, free.size)).tocsr()


def _mcp_distances(grid, named: dict[str, tuple[int, int]]) -> None:
    """scikit-image's MCP_Geometric from each Exit to the later ones (a second baseline)."""
    from skimage.graph import MCP_Geometric

    costs = np.where(grid.planning_free, 1.0, np.inf)
    names = sorted(named)
    for i, source in enumerate(names[:-1]):
        MCP_Geometric(costs, fully_connected=True).find_costs([named[source]], [named[t] for t in names[i + 1:]],
                                                               find_all_ends=True)


def bench_intra_map(exits: int = 10) -> dict[str, float]:
    """Complete graph of `exits` Exits on Willow Garage at 0.05 m/px (1165 x 945 cells)."""
    from scipy import ndimage
    from scipy.sparse.csgraph import dijkstra

    from intentionnet_planner.maplite import load_map_yaml
    from intentionnet_planner.maplite.intra_map import exit_distances

    grid = load_map_yaml(WILLOW)
    labels, _ = ndimage.label(grid.planning_free, structure=np.ones((3, 3)))
    largest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == largest)
    chosen = cells[np.linspace(0, len(cells) - 1, exits).astype(int)]
    named = {f'exit_{i}': (int(r), int(c)) for i, (r, c) in enumerate(chosen)}
    ours_s, distances = timed(lambda: exit_distances(grid, named))
    graph_s, graph = timed(lambda: _grid_graph(grid.planning_free))
    flat = [r * grid.shape[1] + c for r, c in named.values()]
    dijkstra_s, full = timed(lambda: dijkstra(graph, directed=False, indices=flat))
    mcp_s, _ = timed(lambda: _mcp_distances(grid, named))
    corner_cutting = full[0, flat[1]] * grid.resolution
    return {'grid_cells': int(grid.free.size), 'exits': exits, 'pairs': len(distances), 'ours_s': ours_s,
            'baseline_grid_graph_s': graph_s, 'baseline_dijkstra_s': dijkstra_s, 'baseline_mcp_s': mcp_s,
            'baseline_over_ours': (graph_s + dijkstra_s) / ours_s, 'mcp_over_ours': mcp_s / ours_s,
            'astar_minus_corner_cutting_m': distances['exit_0', 'exit_1'] - corner_cutting}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    args = parser.parse_args()
    results = {'osm_load': bench_osm_load(), 'intra_map': bench_intra_map()}
    if args.json:
        print(json.dumps(results, indent=2))
        return
    osm, intra = results['osm_load'], results['intra_map']
    print(f'Northwestern OSM ({osm["walk_graph_edges"]} walk edges): cold {osm["cold_load_s"]:.2f} s, '
          f'cached {1000 * osm["cached_load_s"]:.0f} ms ({osm["cold_over_cached"]:.0f}x faster); '
          f'osmnx graph_from_xml alone {osm["osmnx_graph_from_xml_s"]:.2f} s')
    print(f'intra-map graph, {intra["exits"]} Exits ({intra["pairs"]} pairs) on {intra["grid_cells"]} cells: '
          f'A* {intra["ours_s"]:.2f} s; baselines: csgraph Dijkstra {intra["baseline_dijkstra_s"]:.2f} s + graph '
          f'{intra["baseline_grid_graph_s"]:.2f} s ({intra["baseline_over_ours"]:.1f}x ours), skimage MCP '
          f'{intra["baseline_mcp_s"]:.2f} s ({intra["mcp_over_ours"]:.1f}x ours); A* (no corner cutting) is '
          f'{intra["astar_minus_corner_cutting_m"]:.2f} m longer on exit_0-exit_1')


if __name__ == '__main__':
    main()
