"""Planner speed: grid A* corner to corner on Willow Garage (0.05 m/px), a plan on a real-data site, a tracker tick.

Baselines measured in the same run: networkx's astar_path on the same 8-connected, no-corner-cutting grid graph
with the same octile heuristic (the pure-Python A*); for the tracker, projecting onto the whole leg instead of the
window. Run: python benchmarks/bench_planner.py [--json] [--skip-networkx]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / 'shared' / 'data'
WILLOW = DATA / 'occupancy' / 'willow_navigation_stage' / 'willow-full-0.05.yaml'
OFFICE = DATA / 'occupancy' / 'ipa_test_maps' / 'office_a.yaml'
NORTHWESTERN = DATA / 'osm' / 'northwestern_nu.osm'


def best_of(function, repeats: int) -> tuple[float, object]:
    """Best wall time of `repeats` runs and the last result."""
    best, result = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def largest_region(free: np.ndarray) -> np.ndarray:
    """Cells (row, col) of the largest 8-connected free region."""
    from scipy import ndimage

    labels, _ = ndimage.label(free, structure=np.ones((3, 3)))
    return np.argwhere(labels == np.argmax(np.bincount(labels.ravel())[1:]) + 1)


def corners(free: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """The free cells nearest the grid's bottom-left and top-right corners, in one region."""
    cells = largest_region(free)
    start = cells[np.argmin(cells.sum(axis=1))]
    goal = cells[np.argmax(cells.sum(axis=1))]
    return (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))


def networkx_astar(free: np.ndarray, start, goal) -> tuple[float, float, float]:
    """(graph build s, search s, length in cells) of networkx's A* on the same grid graph."""
    import networkx as nx

    t0 = time.perf_counter()
    graph = nx.Graph()
    rows, cols = free.shape
    for d_row, d_col in ((0, 1), (1, 0), (1, 1), (1, -1)):
        weight = math.hypot(d_row, d_col)
        for r, c in np.argwhere(free):
            r2, c2 = r + d_row, c + d_col
            if not (0 <= r2 < rows and 0 <= c2 < cols and free[r2, c2]):
                continue
            if d_row and d_col and not (free[r2, c] and free[r, c2]):
                continue
            graph.add_edge((int(r), int(c)), (int(r2), int(c2)), weight=weight)
    t1 = time.perf_counter()

    def octile(a, b):
        dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
        return max(dr, dc) + (math.sqrt(2.0) - 1.0) * min(dr, dc)

    length = nx.astar_path_length(graph, start, goal, heuristic=octile, weight='weight')
    return t1 - t0, time.perf_counter() - t1, length


def bench_astar(skip_networkx: bool) -> dict:
    """Willow Garage at 0.05 m/px, inflated by the robot radius, corner to corner."""
    from intentionnet_planner.maplite import load_map_yaml
    from intentionnet_planner.search.grid_astar import GridPlanner, path_length

    grid = load_map_yaml(WILLOW)
    free = grid.planning_free
    start, goal = corners(free)
    build_s, planner = best_of(lambda: GridPlanner(free), 5)
    search_s, cells = best_of(lambda: planner.path(start, goal), 5)
    total_s, _ = best_of(lambda: GridPlanner(free).path(start, goal), 5)
    result = {'grid': f'{free.shape[1]} x {free.shape[0]}', 'free_cells': int(free.sum()),
              'path_m': path_length(cells) * grid.resolution, 'ours_build_ms': build_s * 1e3,
              'ours_search_ms': search_s * 1e3, 'ours_total_ms': total_s * 1e3}
    if not skip_networkx:
        nx_build_s, nx_search_s, nx_cells = networkx_astar(free, start, goal)
        result.update({'networkx_build_s': nx_build_s, 'networkx_search_s': nx_search_s,
                       'networkx_path_m': nx_cells * grid.resolution,
                       'networkx_search_over_ours_total': nx_search_s / total_s})
    return result


def real_site(root: Path) -> tuple[str, str]:
    """A bundle of real data: Willow Garage (floor 1, door on a Northwestern footway) over an IPA office (floor 2)."""
    import yaml

    from intentionnet_planner.maplite import load_gps_layer, load_map_yaml

    willow, office = load_map_yaml(WILLOW), load_map_yaml(OFFICE)
    willow_cells, office_cells = largest_region(willow.planning_free), largest_region(office.planning_free)
    door = willow.cell_to_world(*willow_cells[np.argmin(willow_cells[:, 1])])
    stairs_1 = willow.cell_to_world(*willow_cells[len(willow_cells) // 2])
    stairs_2 = office.cell_to_world(*office_cells[len(office_cells) // 2])
    start = office.cell_to_world(*office_cells[0])
    layer = load_gps_layer(NORTHWESTERN)
    footway = sorted({u for u, v, d in layer.graph.edges(data=True) if d['highway'] == 'footway'}, key=str)
    door_node = footway[0]
    door_xy = np.array(layer.node_xy(door_node))
    goal_node = max(layer.graph.nodes, key=lambda n: math.dist(layer.node_xy(n), door_xy))
    manifest = {
        'name': 'northwestern_real',
        'gps_layer': {'osm': str(NORTHWESTERN)},
        'local_maps': [{'id': 'willow', 'map': str(WILLOW), 'building': 'Willow', 'floor': 1},
                       {'id': 'office', 'map': str(OFFICE), 'building': 'Willow', 'floor': 2}],
        'exits': [
            {'id': 'door', 'type': 'outdoors', 'map': 'willow', 'position': [round(v, 3) for v in door],
             'gps': list(layer.to_latlon(*door_xy))},
            {'id': 'stairs_1', 'type': 'stairs', 'map': 'willow', 'position': [round(v, 3) for v in stairs_1]},
            {'id': 'stairs_2', 'type': 'stairs', 'map': 'office', 'position': [round(v, 3) for v in stairs_2]},
        ],
        'connections': [['stairs_1', 'stairs_2']],
    }
    (root / 'site.yaml').write_text(yaml.safe_dump(manifest))
    lat, lon = layer.to_latlon(*layer.node_xy(goal_node))
    return f'office:{start[0]:.2f},{start[1]:.2f}', f'gps:{lat:.7f},{lon:.7f}'


def bench_plan() -> tuple[dict, object]:
    """Load the real-data site, then plan from the office floor down the stairs, out and across campus."""
    from intentionnet_planner.maplite import load_site, parse_place
    from intentionnet_planner.search.config import PlannerConfig
    from intentionnet_planner.search.route_planner import RoutePlanner

    folder = Path(tempfile.mkdtemp(prefix='bench_planner_'))
    try:
        start_text, goal_text = real_site(folder)
        load_s, site = best_of(lambda: load_site(folder), 1)
        start, goal = parse_place(site, start_text), parse_place(site, goal_text)
        planner_s, planner = best_of(lambda: RoutePlanner(site, PlannerConfig()), 1)
        first_s, route = best_of(lambda: planner.plan(start, goal), 1)
        warm_s, route = best_of(lambda: planner.plan(start, goal), 3)
    finally:
        shutil.rmtree(folder)
    return {'site_load_s': load_s, 'route_planner_build_s': planner_s, 'first_plan_s': first_s,
            'warm_plan_s': warm_s, 'route_m': route.length_m, 'layers': route.layers, 'exits': route.exits,
            'intentions': len(route.intentions), 'walk_graph_nodes': site.gps_layer.graph.number_of_nodes()}, route


def bench_tracker(route) -> dict:
    """Mean and worst time of one tracker update along the whole route, windowed vs whole-leg projection."""
    import shapely

    from intentionnet_planner.intentions.polyline import point_at, project
    from intentionnet_planner.intentions.tracker import IntentionTracker
    from intentionnet_planner.search.config import PlannerConfig

    poses = [(leg.layer, *point_at(leg.control, leg.control_s, s))
             for leg in route.legs for s in np.arange(0.0, leg.length_m, 0.5)]
    tracker = IntentionTracker(route, PlannerConfig())
    ticks = []
    for layer, x, y in poses:
        start = time.perf_counter()
        tracker.update(layer, x, y)
        ticks.append(time.perf_counter() - start)
    leg = max(route.legs, key=lambda leg: len(leg.path))
    line = shapely.LineString(leg.path)
    on_leg = [(x, y) for layer, x, y in poses if layer == leg.layer][:300]
    naive_s, _ = best_of(lambda: [(line.project(shapely.Point(p)), line.distance(shapely.Point(p))) for p in on_leg],
                         3)
    ours_s, _ = best_of(lambda: [project(leg.control, leg.control_s, p, 0.0, 8.0) for p in on_leg], 3)
    return {'ticks': len(ticks), 'tick_mean_ms': statistics.mean(ticks) * 1e3,
            'tick_p99_ms': float(np.percentile(ticks, 99)) * 1e3, 'finished': tracker.finished,
            'leg_path_vertices': len(leg.path), 'leg_control_vertices': len(leg.control),
            'shapely_whole_path_projection_over_ours': naive_s / ours_s}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    parser.add_argument('--skip-networkx', action='store_true', help='leave out the slow networkx baseline')
    args = parser.parse_args()
    astar = bench_astar(args.skip_networkx)
    plan, route = bench_plan()
    tracker = bench_tracker(route)
    results = {'astar_willow_0.05': astar, 'plan_northwestern': plan, 'tracker': tracker,
               'load_average_1min': os.getloadavg()[0]}
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f'A* Willow {astar["grid"]} ({astar["free_cells"]} free cells), corner to corner {astar["path_m"]:.1f} m: '
          f'{astar["ours_total_ms"]:.1f} ms (graph {astar["ours_build_ms"]:.1f} ms + search '
          f'{astar["ours_search_ms"]:.1f} ms)')
    if 'networkx_search_s' in astar:
        print(f'  networkx astar: {astar["networkx_search_s"]:.2f} s search (+ {astar["networkx_build_s"]:.1f} s '
              f'graph), {astar["networkx_path_m"]:.1f} m: {astar["networkx_search_over_ours_total"]:.0f}x slower')
    print(f'plan on Northwestern + Willow + office ({plan["walk_graph_nodes"]} walk nodes): {plan["route_m"]:.0f} m '
          f'through {" > ".join(plan["layers"])}, {plan["intentions"]} intentions; site load {plan["site_load_s"]:.2f}'
          f' s, planner {plan["route_planner_build_s"]:.2f} s, first plan {plan["first_plan_s"] * 1e3:.0f} ms, '
          f'warm {plan["warm_plan_s"] * 1e3:.0f} ms')
    print(f'tracker tick over {tracker["ticks"]} poses: mean {tracker["tick_mean_ms"]:.3f} ms, p99 '
          f'{tracker["tick_p99_ms"]:.3f} ms; shapely projection onto the whole {tracker["leg_path_vertices"]}-vertex '
          f'path takes {tracker["shapely_whole_path_projection_over_ours"]:.1f}x our windowed projection')
    print(f'load average during the run: {results["load_average_1min"]:.1f} on {os.cpu_count()} cores')


if __name__ == '__main__':
    main()
