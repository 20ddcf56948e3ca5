"""Route search (paper 5.2): A* to the Exits of the end maps, Dijkstra over connectivity + GPS graph, polylines."""

from __future__ import annotations

import itertools
from typing import Any

import networkx as nx
import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_planner.intentions.polyline import arc_lengths, clip_by_arc_length, point_at
from intentionnet_planner.search.config import UTM, PlannerConfig
from intentionnet_planner.search.floor_plan import FloorPlanSearch
from intentionnet_planner.search.grid_astar import NoPathError, PlanningError
from intentionnet_planner.search.route import Route, RouteSegment, add_junction_turns, assemble_route

START, GOAL = '__start__', '__goal__'


class RoutePlanner:
    """Plans routes on one site; floor-plan search graphs and Exit-to-Exit paths are built once and reused."""

    def __init__(self, site, config: PlannerConfig):
        self.site = site
        self.config = config
        self.graph = site.routing_graph()
        self._searches: dict[str, FloorPlanSearch] = {}
        self._exit_paths: dict[tuple[str, str], np.ndarray] = {}

    def search(self, map_id: str) -> FloorPlanSearch:
        """The A* search of one floor plan."""
        if map_id not in self._searches:
            grid = self.site.local_maps[map_id].grid
            self._searches[map_id] = FloorPlanSearch(grid, self.config.snap_distance_m,
                                                     self.config.centre_clearance_m)
        return self._searches[map_id]

    def plan(self, start, goal) -> Route:
        """Shortest route from start to goal (Places); PlanningError / NoPathError say why there is none."""
        self.check_place(start, 'start')
        self.check_place(goal, 'goal')
        extra: dict[tuple[Any, Any], np.ndarray] = {}
        try:
            self._attach(START, start, extra, reverse=False)
            self._attach(GOAL, goal, extra, reverse=True)
            self._direct(start, goal, extra)
            try:
                nodes = nx.dijkstra_path(self.graph, START, GOAL, weight='weight')
            except nx.NetworkXNoPath:
                raise NoPathError(f'no route from {_describe(start)} to {_describe(goal)} on site '
                                  f'"{self.site.name}": the goal is not reachable') from None
            segments = [self._segment(a, b, extra) for a, b in itertools.pairwise(nodes)]
        finally:
            self.graph.remove_nodes_from([START, GOAL])
        route = assemble_route(segments, self.config)
        add_junction_turns(route, self._frames(), self._walked_through(route), self.config)
        return route

    def _frames(self) -> dict[str, Pose2D]:
        """Each layer's placement in UTM (floor plans without one are left out)."""
        frames = {UTM: Pose2D(0.0, 0.0, 0.0)}
        for map_id in self.site.local_maps:
            placement = self.site.map_to_utm(map_id)
            if placement is not None:
                frames[map_id] = placement
        return frames

    def _walked_through(self, route: Route) -> list[int]:
        """Legs entered through a door or linkway (not stairs: the flight between floors has its own shape)."""
        entered = []
        for index, leg in enumerate(route.legs[1:], start=1):
            transition = route.segments[leg.segment_indices[0] - 1]
            types = {self.site.exits[name].type for name in (transition.from_exit, transition.to_exit)
                     if name in self.site.exits}
            if 'stairs' not in types:
                entered.append(index)
        return entered

    def check_place(self, place, what: str) -> None:
        """The place's layer exists on this site."""
        if place.layer == UTM:
            if self.site.gps_layer is None:
                raise PlanningError(f'{what} {_describe(place)}: site "{self.site.name}" has no GPS layer')
        elif place.layer not in self.site.local_maps:
            known = ', '.join(sorted(self.site.local_maps)) or 'none'
            raise PlanningError(f'{what} {_describe(place)}: unknown map "{place.layer}" (known: {known})')

    def _attach(self, name: str, place, extra: dict, reverse: bool) -> None:
        """Join an end to the graph: A* to its map's Exits, or onto the nearest walkable way outdoors."""
        self.graph.add_node(name, layer=place.layer, x=place.x, y=place.y)
        if place.layer == UTM:
            pieces = self._gps_access(place, 'goal' if reverse else 'start')
        else:
            pieces = self._floor_plan_access(place, 'goal' if reverse else 'start')
        for node, polyline in pieces:
            self.graph.add_edge(name, node, weight=_length(polyline), kind='intra' if place.layer != UTM else 'gps')
            extra[name, node] = polyline
            extra[node, name] = polyline[::-1]

    def _floor_plan_access(self, place, what: str) -> list[tuple[str, np.ndarray]]:
        """A* from the place to every Exit of its map (one shared search)."""
        exits = [e for e in self.site.exits.values() if e.map == place.layer and e.id in self.site.exit_cells]
        search = self.search(place.layer)
        start = search.snap((place.x, place.y), what)
        paths = search.cell_paths(start, [self.site.exit_cells[e.id] for e in exits])
        return [(e.id, path) for e, path in zip(exits, paths, strict=True) if path is not None]

    def _gps_access(self, place, what: str) -> list[tuple[Any, np.ndarray]]:
        """From the place to both ends of the nearest walkable way, through the nearest point on it."""
        u, v, line, along = self._nearest_way(place, what)
        head = np.vstack([[place.x, place.y], _point_at(line, along)])
        return [(u, np.vstack([head, clip_by_arc_length(line, arc_lengths(line), 0.0, along)[::-1]])),
                (v, np.vstack([head, clip_by_arc_length(line, arc_lengths(line), along, _length(line))]))]

    def _nearest_way(self, place, what: str) -> tuple[Any, Any, np.ndarray, float]:
        """(u, v, polyline from u to v, distance along it) of the walkable way nearest a UTM place."""
        layer = self.site.gps_layer
        (u, v), along, gap = layer.nearest_edge_point(place.x, place.y)
        if gap > self.config.gps_access_max_m:
            raise PlanningError(f'{what} {_describe(place)} is {gap:.0f} m from the nearest walkable way '
                                f'(limit gps_access_max_m = {self.config.gps_access_max_m:g} m)')
        line = layer.edge_polyline(u, v)
        if layer.graph.edges[u, v]['start'] != u:
            along = _length(line) - along
        return u, v, line, along

    def _direct(self, start, goal, extra: dict) -> None:
        """Both ends on one floor plan or one way: the direct path competes with routes through the graph."""
        if start.layer != goal.layer:
            return
        if start.layer == UTM:
            path = self._direct_outdoors(start, goal)
            kind = 'gps'
        else:
            search = self.search(start.layer)
            (path,) = search.cell_paths(search.snap((start.x, start.y), 'start'),
                                        [search.snap((goal.x, goal.y), 'goal')])
            kind = 'intra'
        if path is not None:
            self.graph.add_edge(START, GOAL, weight=_length(path), kind=kind)
            extra[START, GOAL] = path

    def _direct_outdoors(self, start, goal) -> np.ndarray | None:
        """Outdoors: straight across when the ends are as close as a way is allowed to be, or along a shared way."""
        candidates = []
        if np.hypot(goal.x - start.x, goal.y - start.y) <= self.config.gps_access_max_m:
            candidates.append(np.array([[start.x, start.y], [goal.x, goal.y]]))
        u, v, line, s_start = self._nearest_way(start, 'start')
        u2, v2, _, s_goal = self._nearest_way(goal, 'goal')
        if (u2, v2) == (u, v):
            along = clip_by_arc_length(line, arc_lengths(line), min(s_start, s_goal), max(s_start, s_goal))
            candidates.append(np.vstack([[start.x, start.y], along if s_start <= s_goal else along[::-1],
                                         [goal.x, goal.y]]))
        return min(candidates, key=_length) if candidates else None

    def _segment(self, a: Any, b: Any, extra: dict) -> RouteSegment:
        """The metric polyline (or the transition) of one edge of the topological path."""
        data = self.graph.edges[a, b]
        kind = data.get('kind')
        names = (a if a in self.site.exits else None, b if b in self.site.exits else None)
        if (a, b) in extra:
            layer = self.graph.nodes[a if a in (START, GOAL) else b]['layer'] if kind != 'gps' else UTM
            return RouteSegment(layer, kind, extra[a, b], *names)
        if kind == 'gps':
            return RouteSegment(UTM, 'gps', self.site.gps_layer.edge_polyline(a, b), *names)
        if kind == 'intra':
            return RouteSegment(self.site.exits[a].map, 'intra', self._exit_path(a, b), a, b)
        if kind == 'inter_map':
            arrival = self.site.exits[b]
            return RouteSegment(arrival.map, 'inter_map', self._exit_point(b), a, b)
        if kind == 'inter_layer':
            exit_id = a if a in self.site.exits else b
            if b in self.site.exits:  # coming in from the GPS layer
                return RouteSegment(self.site.exits[b].map, 'inter_layer', self._exit_point(b), exit_id, exit_id)
            return RouteSegment(UTM, 'inter_layer', np.array([self.site.gps_layer.node_xy(b)]), exit_id, exit_id)
        raise PlanningError(f'edge {a} - {b} of site "{self.site.name}" has an unknown kind {kind!r}')

    def _exit_point(self, exit_id: str) -> np.ndarray:
        """The Exit's (snapped) cell centre as a 1 x 2 polyline."""
        exit_ = self.site.exits[exit_id]
        return self.search(exit_.map).polyline(np.array([self.site.exit_cells[exit_id]]))

    def _exit_path(self, a: str, b: str) -> np.ndarray:
        """A* between two Exits of one map (cached both ways)."""
        if (a, b) not in self._exit_paths:
            search = self.search(self.site.exits[a].map)
            (path,) = search.cell_paths(self.site.exit_cells[a], [self.site.exit_cells[b]])
            if path is None:
                raise NoPathError(f'Exits "{a}" and "{b}" do not reach each other on map "{self.site.exits[a].map}"')
            self._exit_paths[a, b], self._exit_paths[b, a] = path, path[::-1]
        return self._exit_paths[a, b]


def plan_route(site, start, goal, config: PlannerConfig | None = None) -> Route:
    """One route on a site (a RoutePlanner reuses its search graphs across plans)."""
    return RoutePlanner(site, config or PlannerConfig()).plan(start, goal)


def _describe(place) -> str:
    """A place as the user wrote it, roughly."""
    return f'{place.layer}:{place.x:.2f},{place.y:.2f}'


def _length(polyline: np.ndarray) -> float:
    """Length of a polyline in metres."""
    return float(arc_lengths(polyline)[-1]) if len(polyline) else 0.0


def _point_at(line: np.ndarray, along: float) -> np.ndarray:
    """The point `along` metres down a polyline."""
    return point_at(line, arc_lengths(line), along)
