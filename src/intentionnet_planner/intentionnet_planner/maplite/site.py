"""Site bundles (maps/<site>/site.yaml): floor plans, Exits and the OSM layer joined in one connectivity graph."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
import yaml

from intentionnet_common.geometry import Pose2D
from intentionnet_planner.maplite import cache
from intentionnet_planner.maplite.edge_weights import EdgeWeights, EdgeWeightsError
from intentionnet_planner.maplite.gps_layer import GpsLayer, OsmError, UtmProjection, load_gps_layer
from intentionnet_planner.maplite.intra_map import exit_distances, reachable_groups
from intentionnet_planner.maplite.occupancy import DEFAULT_ROBOT_RADIUS_M, MapFileError, OccupancyMap, load_map_yaml

MANIFEST = 'site.yaml'
EXIT_TYPES = ('stairs', 'linkway', 'outdoors')
SITE_KEYS = {'name', 'description', 'gps_layer', 'local_maps', 'exits', 'connections'}
GPS_LAYER_KEYS = {'osm'}
LOCAL_MAP_KEYS = {'id', 'map', 'building', 'floor', 'rotation_deg', 'description'}
EXIT_KEYS = {'id', 'type', 'map', 'position', 'gps', 'description'}
MAPLITE_DEFAULTS: dict[str, float] = {
    'robot_radius_m': DEFAULT_ROBOT_RADIUS_M,  # Spot's half width plus margin: inflation of the floor plans
    'exit_snap_m': 1.0,            # an Exit in a doorway narrower than the robot is moved this far at most
    'max_exit_to_way_m': 25.0,     # an outdoors Exit farther than this from a walkable OSM way is an error
    'max_placement_rms_m': 15.0,   # outdoors Exits whose gps disagree more than this with the floor plan
    'stairs_edge_m': 10.0,         # cost of one flight of stairs in metres of level walking
}


class SiteError(ValueError):
    """A site bundle that cannot be used; `problems` lists every problem found (file, key, what is wrong)."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__('site bundle rejected:\n  ' + '\n  '.join(problems))
        self.problems = problems


@dataclass(frozen=True)
class Exit:
    """A door, stair or linkway end on a floor plan (position in metres of that map's frame)."""

    id: str
    type: str
    map: str
    position: tuple[float, float]
    gps: tuple[float, float] | None = None


@dataclass
class LocalMap:
    """One floor plan of the local map layer."""

    id: str
    building: str | None
    floor: int | float | None
    grid: OccupancyMap
    rotation_deg: float | None = None


@dataclass(frozen=True)
class Place:
    """A point on one layer: `utm` (easting, northing) or a local map id (metres in that map)."""

    layer: str
    x: float
    y: float


@dataclass
class Site:
    """A loaded site bundle: GPS layer, local map layer and the Exit connectivity graph."""

    name: str
    root: Path
    local_maps: dict[str, LocalMap]
    exits: dict[str, Exit]
    connections: list[tuple[str, str]]
    gps_layer: GpsLayer | None
    connectivity: nx.Graph
    edge_weights: EdgeWeights
    exit_cells: dict[str, tuple[int, int]] = field(default_factory=dict)
    placements: dict[str, Pose2D] = field(default_factory=dict)
    projection: UtmProjection | None = None

    def map_to_utm(self, map_id: str) -> Pose2D | None:
        """Where the floor plan's frame lies in UTM (x, y = easting, northing of its origin; yaw of its x axis)."""
        if map_id not in self.local_maps:
            raise KeyError(f'unknown local map "{map_id}" (known: {", ".join(sorted(self.local_maps))})')
        return self.placements.get(map_id)

    def map_point_to_utm(self, map_id: str, x: float, y: float) -> tuple[float, float] | None:
        """UTM position of a point on a placed floor plan (None when the map is not placed)."""
        pose = self.map_to_utm(map_id)
        if pose is None:
            return None
        placed = pose.compose(Pose2D(x, y, 0.0))
        return placed.x, placed.y

    def record_walked_distance(self, exit_a: str, exit_b: str, distance_m: float) -> float:
        """Fold an odometry distance walked between two Exits of one map into that edge; persist; new weight."""
        if not self.connectivity.has_edge(exit_a, exit_b) or self.connectivity.edges[exit_a, exit_b]['kind'] != 'intra':
            raise KeyError(f'"{exit_a}" - "{exit_b}" is not an intra-map edge of site "{self.name}"')
        mean = self.edge_weights.record(exit_a, exit_b, distance_m)
        self.edge_weights.save()
        edge = self.connectivity.edges[exit_a, exit_b]
        edge['weight'] = mean
        edge['walks'] = self.edge_weights.walks(exit_a, exit_b)
        return mean

    def routing_graph(self) -> nx.Graph:
        """Connectivity graph and GPS walk graph in one graph (edge `weight` in metres) for route search."""
        if self.gps_layer is None:
            return self.connectivity.copy()
        combined = nx.Graph()
        combined.add_nodes_from((n, {**d, 'layer': 'utm'}) for n, d in self.gps_layer.graph.nodes(data=True))
        combined.add_edges_from((u, v, {**d, 'kind': 'gps'}) for u, v, d in self.gps_layer.graph.edges(data=True))
        combined.add_nodes_from(self.connectivity.nodes(data=True))
        combined.add_edges_from(self.connectivity.edges(data=True))
        return combined


def parse_place(site: Site, text: str) -> Place:
    """`MAP_ID:X,Y` (metres on that map) or `gps:LAT,LON` (to UTM) -> Place."""
    layer, sep, rest = text.partition(':')
    numbers = rest.split(',')
    try:
        a, b = (float(v) for v in numbers)
    except ValueError:
        raise ValueError(f'place "{text}": expected MAP_ID:X,Y or gps:LAT,LON') from None
    if not sep:
        raise ValueError(f'place "{text}": expected MAP_ID:X,Y or gps:LAT,LON')
    if layer == 'gps':
        if site.projection is None:
            raise ValueError(f'place "{text}": site "{site.name}" has no GPS layer')
        if not (-90.0 <= a <= 90.0 and -180.0 <= b <= 180.0):
            raise ValueError(f'place "{text}": latitude/longitude out of range')
        return Place('utm', *site.projection.to_utm(a, b))
    if layer not in site.local_maps:
        raise ValueError(f'place "{text}": unknown map "{layer}" (known: gps, {", ".join(sorted(site.local_maps))})')
    if not site.local_maps[layer].grid.contains(a, b):
        raise ValueError(f'place "{text}": outside map "{layer}"')
    return Place(layer, a, b)


def load_site(path: str | Path, robot_radius: float = DEFAULT_ROBOT_RADIUS_M, use_cache: bool = True,
              settings: dict[str, float] | None = None) -> Site:
    """Load and validate a site bundle; raise SiteError listing every problem, never return a half-loaded site."""
    builder = _SiteBuilder(path, {**MAPLITE_DEFAULTS, **(settings or {}), 'robot_radius_m': robot_radius}, use_cache)
    return builder.build()


def manifest_path(path: str | Path) -> Path:
    """site.yaml of a bundle given either the folder or the manifest itself."""
    path = Path(path)
    return path / MANIFEST if path.is_dir() else path


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _is_pair(value: Any) -> bool:
    return isinstance(value, list | tuple) and len(value) == 2 and all(_is_number(v) for v in value)


class _SiteBuilder:
    """Collects problems through every stage, so one `map check` shows them all."""

    def __init__(self, path: str | Path, settings: dict[str, float], use_cache: bool) -> None:
        self.manifest = manifest_path(path)
        self.root = self.manifest.parent
        self.settings = settings
        self.use_cache = use_cache
        self.problems: list[str] = []
        self.where = self.manifest.name

    def problem(self, message: str) -> None:
        self.problems.append(f'{self.where}: {message}')

    def build(self) -> Site:
        data = self._read_manifest()
        for key in data:
            if key not in SITE_KEYS:
                self.problem(f'unknown key "{key}" (known: {", ".join(sorted(SITE_KEYS))})')
        maps = self._local_maps(data.get('local_maps'))
        exits = self._exits(data.get('exits'), maps)
        gps_layer = self._gps_layer(data.get('gps_layer'))
        projection = gps_layer.projection if gps_layer else self._projection_from_exits(exits)
        connections = self._connections(data.get('connections') or [], exits)
        graph = nx.Graph()
        cells = self._intra_edges(graph, maps, exits)
        placements = self._placements(maps, exits, projection)
        self._inter_map_edges(graph, connections, exits, placements)
        if gps_layer is not None:
            self._inter_layer_edges(graph, gps_layer, exits)
        weights = self._edge_weights(graph)
        if self.problems:
            raise SiteError(self.problems)
        name = data.get('name') or self.root.name
        return Site(name=str(name), root=self.root, local_maps=maps, exits=exits, connections=connections,
                    gps_layer=gps_layer, connectivity=graph, edge_weights=weights, exit_cells=cells,
                    placements=placements, projection=projection)

    def _read_manifest(self) -> dict[str, Any]:
        try:
            data = yaml.safe_load(self.manifest.read_text())
        except OSError as exc:
            raise SiteError([f'{self.manifest}: cannot read the site manifest ({exc.strerror or exc})']) from exc
        except yaml.YAMLError as exc:
            raise SiteError([f'{self.manifest}: not valid YAML: {exc}']) from exc
        if not isinstance(data, dict):
            raise SiteError([f'{self.manifest}: expected a mapping with name, gps_layer, local_maps, exits'])
        return data

    def _entries(self, value: Any, key: str) -> list[dict[str, Any]]:
        """A list of mappings under a top-level key."""
        if value is None:
            self.problem(f'missing key "{key}" (a list)')
            return []
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            self.problem(f'"{key}" must be a list of mappings')
            return []
        return value

    def _check_keys(self, where: str, entry: dict[str, Any], known: set[str], required: tuple[str, ...]) -> bool:
        ok = True
        for key in entry:
            if key not in known:
                self.problem(f'{where}: unknown key "{key}" (known: {", ".join(sorted(known))})')
        for key in required:
            if key not in entry:
                self.problem(f'{where}: missing key "{key}"')
                ok = False
        return ok

    def _unique_id(self, where: str, entry: dict[str, Any], seen: set[str]) -> str | None:
        ident = entry.get('id')
        if not isinstance(ident, str) or not ident or ':' in ident:
            self.problem(f'{where}: "id" must be a non-empty string without ":", got {ident!r}')
            return None
        if ident in seen:
            self.problem(f'{where}: duplicate id "{ident}"')
            return None
        seen.add(ident)
        return ident

    def _local_maps(self, value: Any) -> dict[str, LocalMap]:
        maps: dict[str, LocalMap] = {}
        seen: set[str] = set()
        for index, entry in enumerate(self._entries(value, 'local_maps')):
            where = f'local_maps[{index}]'
            if not self._check_keys(where, entry, LOCAL_MAP_KEYS, ('id', 'map')):
                continue
            ident = self._unique_id(where, entry, seen)
            if ident is None:
                continue
            if entry.get('floor') is not None and not _is_number(entry['floor']):
                self.problem(f'{where} ({ident}): "floor" must be a number (1, 2, -1, 1.5), got {entry["floor"]!r}')
            rotation = entry.get('rotation_deg')
            if rotation is not None and not _is_number(rotation):
                self.problem(f'{where} ({ident}): "rotation_deg" must be a number of degrees, got {rotation!r}')
            try:
                grid = load_map_yaml(self.root / str(entry['map']), self.settings['robot_radius_m'], map_id=ident)
            except MapFileError as exc:
                self.problem(f'{where} ({ident}): "map": {exc}')
                continue
            building = entry.get('building')
            maps[ident] = LocalMap(ident, None if building is None else str(building), entry.get('floor'), grid,
                                   float(rotation) if _is_number(rotation) else None)
        return maps

    def _exits(self, value: Any, maps: dict[str, LocalMap]) -> dict[str, Exit]:
        exits: dict[str, Exit] = {}
        seen: set[str] = set()
        for index, entry in enumerate(self._entries(value, 'exits')):
            where = f'exits[{index}]'
            if not self._check_keys(where, entry, EXIT_KEYS, ('id', 'type', 'map', 'position')):
                continue
            ident = self._unique_id(where, entry, seen)
            if ident is None:
                continue
            where = f'{where} ({ident})'
            exit_ = self._exit(where, ident, entry, maps)
            if exit_ is not None:
                exits[ident] = exit_
        return exits

    def _exit(self, where: str, ident: str, entry: dict[str, Any], maps: dict[str, LocalMap]) -> Exit | None:
        ok = True
        if entry['type'] not in EXIT_TYPES:
            self.problem(f'{where}: "type" must be one of {", ".join(EXIT_TYPES)}, got {entry["type"]!r}')
            ok = False
        if entry['map'] not in maps:
            known = ', '.join(sorted(maps)) or 'none loaded'
            self.problem(f'{where}: "map" "{entry["map"]}" is not a loaded local map id (known: {known})')
            ok = False
        if not _is_pair(entry['position']):
            self.problem(f'{where}: "position" must be [x, y] in metres, got {entry["position"]!r}')
            ok = False
        gps = entry.get('gps')
        if gps is not None and not (_is_pair(gps) and abs(gps[0]) <= 90 and abs(gps[1]) <= 180):
            self.problem(f'{where}: "gps" must be [lat, lon] in degrees, got {gps!r}')
            ok = False
        if gps is not None and entry['type'] != 'outdoors':
            self.problem(f'{where}: only outdoors Exits have "gps" (this one is {entry["type"]})')
        if not ok:
            return None
        position = (float(entry['position'][0]), float(entry['position'][1]))
        grid = maps[entry['map']].grid
        if not grid.contains(*position):
            self.problem(f'{where}: position {list(position)} is outside map "{entry["map"]}" '
                         f'({grid.origin[0]:g}..{grid.origin[0] + grid.width_m:g} x '
                         f'{grid.origin[1]:g}..{grid.origin[1] + grid.height_m:g} m)')
            return None
        if not grid.is_free(*position):
            self.problem(f'{where}: position {list(position)} is inside a wall or unknown space '
                         f'of map "{entry["map"]}"')
            return None
        latlon = None if gps is None else (float(gps[0]), float(gps[1]))
        return Exit(ident, entry['type'], entry['map'], position, latlon)

    def _gps_layer(self, value: Any) -> GpsLayer | None:
        if value is None:
            return None
        if not isinstance(value, dict) or 'osm' not in value:
            self.problem('"gps_layer" must be a mapping with key "osm" (an .osm or .osm.bz2 file)')
            return None
        for key in value:
            if key not in GPS_LAYER_KEYS:
                self.problem(f'gps_layer: unknown key "{key}" (known: {", ".join(sorted(GPS_LAYER_KEYS))})')
        path = self.root / str(value['osm'])
        if not path.is_file():
            self.problem(f'gps_layer: "osm": {path}: OSM file not found')
            return None
        try:
            return cache.cached(self.root, 'gps', cache.file_digest([path]), lambda: load_gps_layer(path),
                                self.use_cache)
        except OsmError as exc:
            self.problem(f'gps_layer: "osm": {exc}')
            return None

    def _projection_from_exits(self, exits: dict[str, Exit]) -> UtmProjection | None:
        """Without a GPS layer, the UTM zone of the first Exit with gps (floor plans can still be placed)."""
        for exit_ in exits.values():
            if exit_.gps is not None:
                return UtmProjection.for_point(*exit_.gps)
        return None

    def _connections(self, value: Any, exits: dict[str, Exit]) -> list[tuple[str, str]]:
        if not isinstance(value, list):
            self.problem('"connections" must be a list of [exit_id, exit_id] pairs')
            return []
        pairs: list[tuple[str, str]] = []
        for index, pair in enumerate(value):
            where = f'connections[{index}]'
            if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(p, str) for p in pair)):
                self.problem(f'{where}: expected [exit_id, exit_id], got {pair!r}')
                continue
            unknown = [p for p in pair if p not in exits]
            for name in unknown:
                self.problem(f'{where}: unknown Exit id "{name}"')
            if unknown:
                continue
            a, b = exits[pair[0]], exits[pair[1]]
            if a.map == b.map:
                self.problem(f'{where}: "{a.id}" and "{b.id}" are on the same map "{a.map}" (that edge is intra-map)')
            elif 'outdoors' in (a.type, b.type):
                self.problem(f'{where}: outdoors Exits join the GPS layer, not other maps ("{a.id}", "{b.id}")')
            else:
                pairs.append((a.id, b.id))
        return pairs

    def _intra_edges(self, graph: nx.Graph, maps: dict[str, LocalMap],
                     exits: dict[str, Exit]) -> dict[str, tuple[int, int]]:
        """Exit nodes and complete graphs of A*-distance edges per map; report Exits that cannot reach each other."""
        cells: dict[str, tuple[int, int]] = {}
        for exit_ in exits.values():
            graph.add_node(exit_.id, layer=exit_.map, type=exit_.type, x=exit_.position[0], y=exit_.position[1])
            cell = maps[exit_.map].grid.nearest_planning_cell(*exit_.position, self.settings['exit_snap_m'])
            if cell is None:
                self.problem(f'exits ({exit_.id}): no room for a robot of radius {self.settings["robot_radius_m"]} m '
                             f'within {self.settings["exit_snap_m"]} m of {list(exit_.position)} on map "{exit_.map}"')
            else:
                cells[exit_.id] = cell
        for map_id, local_map in maps.items():
            on_map = {e: cells[e] for e in sorted(cells) if exits[e].map == map_id}
            if len(on_map) < 2:
                continue
            key = cache.file_digest(_map_sources(local_map.grid), sorted(on_map.items()),
                                    self.settings['robot_radius_m'])
            distances = cache.cached(self.root, f'intra-{map_id}', key,
                                     lambda g=local_map.grid, c=on_map: exit_distances(g, c), self.use_cache)
            groups = reachable_groups(list(on_map), distances)
            if len(groups) > 1:
                listed = ' | '.join(', '.join(g) for g in groups)
                self.problem(f'map "{map_id}": Exits cannot reach each other for a robot of radius '
                             f'{self.settings["robot_radius_m"]} m; reachable groups: {listed}')
            for (a, b), metres in distances.items():
                if math.isfinite(metres):
                    graph.add_edge(a, b, kind='intra', map=map_id, weight=metres, astar_m=metres, walks=0)
        return cells

    def _placements(self, maps: dict[str, LocalMap], exits: dict[str, Exit],
                    projection: UtmProjection | None) -> dict[str, Pose2D]:
        """Each floor plan's pose in UTM from its outdoors Exits' gps; floors of a building share it."""
        placements: dict[str, Pose2D] = {}
        if projection is None:
            return placements
        for map_id, local_map in maps.items():
            anchors = [e for e in exits.values() if e.map == map_id and e.gps is not None]
            if not anchors:
                continue
            local = np.array([e.position for e in anchors])
            utm = np.array([projection.to_utm(*e.gps) for e in anchors])
            pose, rms = _rigid_fit(local, utm, local_map.rotation_deg)
            if rms > self.settings['max_placement_rms_m']:
                self.problem(f'map "{map_id}": the gps of its outdoors Exits disagree with their positions on the '
                             f'floor plan by {rms:.1f} m rms (limit {self.settings["max_placement_rms_m"]} m)')
            placements[map_id] = pose
        for map_id, local_map in maps.items():
            if map_id in placements or local_map.building is None:
                continue
            placed = [m for m in placements if maps[m].building == local_map.building]
            if placed:
                floor = local_map.floor if _is_number(local_map.floor) else 0
                nearest = min(placed, key=lambda m: abs((maps[m].floor if _is_number(maps[m].floor) else 0) - floor))
                placements[map_id] = placements[nearest]
        return placements

    def _inter_map_edges(self, graph: nx.Graph, connections: list[tuple[str, str]], exits: dict[str, Exit],
                         placements: dict[str, Pose2D]) -> None:
        for a, b in connections:
            weight = self.settings['stairs_edge_m'] if 'stairs' in (exits[a].type, exits[b].type) else 0.0
            if weight == 0.0 and exits[a].map in placements and exits[b].map in placements:
                pa = placements[exits[a].map].compose(Pose2D(*exits[a].position, 0.0))
                pb = placements[exits[b].map].compose(Pose2D(*exits[b].position, 0.0))
                weight = math.hypot(pa.x - pb.x, pa.y - pb.y)
            graph.add_edge(a, b, kind='inter_map', weight=weight)

    def _inter_layer_edges(self, graph: nx.Graph, gps_layer: GpsLayer, exits: dict[str, Exit]) -> None:
        """Join each outdoors Exit to the nearest walkable point of the GPS layer (splitting that way)."""
        limit = self.settings['max_exit_to_way_m']
        for exit_ in exits.values():
            if exit_.type != 'outdoors':
                continue
            if exit_.gps is None:
                self.problem(f'exits ({exit_.id}): an outdoors Exit needs "gps" when the site has a GPS layer')
                continue
            easting, northing = gps_layer.to_utm(*exit_.gps)
            (_, _), _, gap = gps_layer.nearest_edge_point(easting, northing)
            if gap > limit:
                self.problem(f'exits ({exit_.id}): gps {list(exit_.gps)} is {gap:.1f} m from the nearest walkable '
                             f'OSM way (limit {limit:g} m)')
                continue
            node, gap = gps_layer.attach(f'gps:{exit_.id}', easting, northing)
            graph.add_node(node, layer='utm', x=gps_layer.node_xy(node)[0], y=gps_layer.node_xy(node)[1])
            graph.add_edge(exit_.id, node, kind='inter_layer', weight=gap)

    def _edge_weights(self, graph: nx.Graph) -> EdgeWeights:
        """Learned intra-map weights from edge_weights.yaml replace the A* estimates."""
        try:
            weights = EdgeWeights.load(self.root / 'edge_weights.yaml')
        except EdgeWeightsError as exc:
            self.problems.append(str(exc))
            return EdgeWeights(self.root / 'edge_weights.yaml')
        for (a, b), (mean, walks) in weights.items():
            if graph.has_edge(a, b) and graph.edges[a, b]['kind'] == 'intra':
                graph.edges[a, b].update(weight=mean, walks=walks)
        return weights


def _map_sources(grid: OccupancyMap) -> list[Path]:
    """The YAML and image files a floor plan was read from."""
    if grid.source is None:
        return []
    image = yaml.safe_load(grid.source.read_text())['image']
    image_path = Path(image) if Path(image).is_absolute() else grid.source.parent / image
    return [grid.source, image_path]


def _rigid_fit(local: np.ndarray, utm: np.ndarray, rotation_deg: float | None) -> tuple[Pose2D, float]:
    """Rotation + translation taking map points to UTM (least squares; one point uses rotation_deg); rms residual."""
    if len(local) == 1:
        theta = math.radians(rotation_deg or 0.0)
    else:
        p, q = local - local.mean(axis=0), utm - utm.mean(axis=0)
        theta = math.atan2(float(np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])), float(np.sum(p * q)))
    rotation = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    translation = utm.mean(axis=0) - rotation @ local.mean(axis=0)
    residual = utm - (local @ rotation.T + translation)
    rms = float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))
    return Pose2D(float(translation[0]), float(translation[1]), theta), rms
