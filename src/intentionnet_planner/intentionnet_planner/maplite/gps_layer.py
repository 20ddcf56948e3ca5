"""The GPS map layer: an OpenStreetMap extract filtered to what a legged robot may walk, in UTM metres."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import substring

WALKABLE_HIGHWAYS = frozenset({
    'footway', 'path', 'pedestrian', 'steps', 'living_street', 'residential', 'service',
    'unclassified', 'tertiary', 'tertiary_link', 'corridor', 'sidewalk', 'crossing', 'track',
})
NEVER_WALKABLE_HIGHWAYS = frozenset({'motorway', 'motorway_link', 'trunk', 'trunk_link', 'construction', 'proposed'})
SIDEWALK_VALUES = frozenset({'both', 'left', 'right', 'yes', 'separate'})
FOOT_ALLOWED = frozenset({'yes', 'designated', 'permissive'})
EXTRA_WAY_TAGS = ('foot', 'sidewalk', 'building', 'railway', 'footway', 'crossing', 'indoor')
SAME_NODE_M = 1.0  # an attachment point this close to a graph node uses the node instead of splitting


class UtmProjection:
    """WGS84 <-> one UTM zone (pyproj transformers are made once per zone)."""

    _transformers: dict[tuple[str, bool], Any] = {}  # noqa: RUF012 - a process-wide cache on purpose

    def __init__(self, crs: str) -> None:
        self.crs = crs

    @classmethod
    def for_point(cls, lat: float, lon: float) -> UtmProjection:
        """The UTM zone that holds a point (north or south)."""
        zone = int((lon + 180.0) // 6.0) % 60 + 1
        return cls(f'EPSG:{32600 + zone if lat >= 0 else 32700 + zone}')

    def _transformer(self, inverse: bool):
        """A cached pyproj transformer in (x, y) = (lon, lat) / (e, n) order."""
        from pyproj import Transformer

        key = (self.crs, inverse)
        if key not in self._transformers:
            src, dst = ('EPSG:4326', self.crs) if not inverse else (self.crs, 'EPSG:4326')
            self._transformers[key] = Transformer.from_crs(src, dst, always_xy=True)
        return self._transformers[key]

    def to_utm(self, lat: float, lon: float) -> tuple[float, float]:
        """(easting, northing) of a WGS84 point."""
        e, n = self._transformer(False).transform(lon, lat)
        return float(e), float(n)

    def to_latlon(self, easting: float, northing: float) -> tuple[float, float]:
        """(lat, lon) of a UTM point."""
        lon, lat = self._transformer(True).transform(easting, northing)
        return float(lat), float(lon)


class OsmError(ValueError):
    """An OSM extract that cannot serve as a GPS layer; the message names the file."""


def _tag(data: dict[str, Any], key: str) -> set[str]:
    """A way tag as a set of strings (simplified edges may merge several values into a list)."""
    value = data.get(key)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return set()
    return {str(v) for v in value} if isinstance(value, list) else {str(value)}


def is_walkable(data: dict[str, Any]) -> bool:
    """Whether a legged robot may walk an OSM way, from its tags (roads only with sidewalks or low traffic)."""
    highway = _tag(data, 'highway')
    foot = _tag(data, 'foot')
    if not highway or highway & NEVER_WALKABLE_HIGHWAYS or 'no' in foot:
        return False
    if _tag(data, 'area') & {'yes'} or _tag(data, 'building') or _tag(data, 'railway') or _tag(data, 'landuse'):
        return False
    if _tag(data, 'access') & {'private', 'no'} and not foot & FOOT_ALLOWED:
        return False
    return bool(highway & WALKABLE_HIGHWAYS or _tag(data, 'sidewalk') & SIDEWALK_VALUES or foot & FOOT_ALLOWED)


@dataclass
class GpsLayer:
    """Walk graph (undirected, UTM metres; nodes have x, y; edges length, weight, geometry from node `start`)."""

    graph: nx.Graph
    crs: str
    buildings: list[Polygon] = field(default_factory=list)
    walkways: list[LineString] = field(default_factory=list)
    source: Path | None = None

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop('_edge_index', None)
        return state

    @property
    def projection(self) -> UtmProjection:
        """The UTM zone of this layer."""
        return UtmProjection(self.crs)

    def to_utm(self, lat: float, lon: float) -> tuple[float, float]:
        """(easting, northing) in this layer's UTM zone."""
        return self.projection.to_utm(lat, lon)

    def to_latlon(self, easting: float, northing: float) -> tuple[float, float]:
        """(lat, lon) of a UTM point."""
        return self.projection.to_latlon(easting, northing)

    def node_xy(self, node: Any) -> tuple[float, float]:
        """UTM position of a graph node."""
        data = self.graph.nodes[node]
        return float(data['x']), float(data['y'])

    def edge_polyline(self, u: Any, v: Any) -> np.ndarray:
        """The edge's polyline (N x 2 metres) oriented from u to v."""
        data = self.graph.edges[u, v]
        coords = np.asarray(data['geometry'].coords, dtype=float)
        return coords if data['start'] == u else coords[::-1]

    def nearest_edge_point(self, easting: float, northing: float) -> tuple[tuple[Any, Any], float, float]:
        """((u, v), distance along the edge's geometry, distance from the point) of the closest walkable edge."""
        from shapely import STRtree

        if '_edge_index' not in self.__dict__:
            edges = list(self.graph.edges)
            self.__dict__['_edge_index'] = (STRtree([self.graph.edges[e]['geometry'] for e in edges]), edges)
        tree, edges = self.__dict__['_edge_index']
        point = Point(easting, northing)
        index = int(tree.nearest(point))
        geometry = self.graph.edges[edges[index]]['geometry']
        return edges[index], float(geometry.project(point)), float(geometry.distance(point))

    def attach(self, name: str, easting: float, northing: float) -> tuple[Any, float]:
        """Join a point to the walk graph at its nearest walkable point, splitting that edge; (node, gap in m)."""
        (u, v), along, gap = self.nearest_edge_point(easting, northing)
        data = self.graph.edges[u, v]
        geometry = data['geometry']
        start, end = data['start'], v if data['start'] == u else u
        if along <= SAME_NODE_M:
            return start, math.dist(self.node_xy(start), (easting, northing))
        if geometry.length - along <= SAME_NODE_M:
            return end, math.dist(self.node_xy(end), (easting, northing))
        point = geometry.interpolate(along)
        self.graph.remove_edge(u, v)
        self.graph.add_node(name, x=point.x, y=point.y, attached=True)
        for a, b, piece in ((start, name, substring(geometry, 0.0, along)),
                            (name, end, substring(geometry, along, geometry.length))):
            self.graph.add_edge(a, b, **{**data, 'geometry': piece, 'start': a, 'length': piece.length,
                                         'weight': piece.length})
        self.__dict__.pop('_edge_index', None)
        return name, gap


def load_gps_layer(path: str | Path) -> GpsLayer:
    """Load an .osm / .osm.bz2 extract offline: walkable ways, largest connected component, UTM, polylines."""
    import osmnx as ox

    path = Path(path)
    if not path.is_file():
        raise OsmError(f'{path}: OSM file not found')
    saved_tags = list(ox.settings.useful_tags_way)
    ox.settings.useful_tags_way = sorted({*saved_tags, *EXTRA_WAY_TAGS})
    try:
        raw = ox.graph_from_xml(path, simplify=False, retain_all=True)
    except Exception as exc:  # osmnx raises many types for a bad file; the message is what matters
        raise OsmError(f'{path}: not a readable OSM XML extract ({type(exc).__name__}: {exc})') from exc
    finally:
        ox.settings.useful_tags_way = saved_tags
    raw.remove_edges_from([(u, v, k) for u, v, k, d in raw.edges(keys=True, data=True) if not is_walkable(d)])
    raw.remove_nodes_from([n for n in list(raw.nodes) if raw.degree(n) == 0])
    if raw.number_of_edges() == 0:
        raise OsmError(f'{path}: no walkable ways (footway, path, pedestrian, steps, residential, service, ...)')
    largest = max(nx.weakly_connected_components(raw), key=len)
    raw = raw.subgraph(largest).copy()
    simplified = ox.simplify_graph(raw, edge_attrs_differ=['highway'])
    projected = ox.project_graph(simplified)
    crs = projected.graph['crs']
    crs = crs.to_string() if hasattr(crs, 'to_string') else str(crs)
    graph = _undirected_with_geometry(projected)
    walkways = [data['geometry'] for _, _, data in graph.edges(data=True)]
    return GpsLayer(graph=graph, crs=crs, buildings=_building_footprints(path, crs), walkways=walkways, source=path)


def _undirected_with_geometry(projected: nx.MultiDiGraph) -> nx.Graph:
    """One undirected edge per node pair (the shortest), each with a LineString in metres starting at `start`."""
    graph = nx.Graph(crs=projected.graph['crs'])
    for node, data in projected.nodes(data=True):
        graph.add_node(node, x=float(data['x']), y=float(data['y']), lat=float(data.get('lat', math.nan)),
                       lon=float(data.get('lon', math.nan)))
    for u, v, data in projected.edges(data=True):
        if u == v:
            continue
        geometry = data.get('geometry') or LineString([(graph.nodes[u]['x'], graph.nodes[u]['y']),
                                                      (graph.nodes[v]['x'], graph.nodes[v]['y'])])
        length = float(geometry.length)
        if graph.has_edge(u, v) and graph.edges[u, v]['length'] <= length:
            continue
        graph.add_edge(u, v, geometry=geometry, start=u, length=length, weight=length,
                       highway=data.get('highway'), name=data.get('name'), osmid=data.get('osmid'))
    return graph


def _building_footprints(path: Path, crs: str) -> list[Polygon]:
    """Building outlines (ways and multipolygons tagged building=*) in UTM."""
    import osmnx as ox
    from osmnx._errors import InsufficientResponseError

    try:
        features = ox.features_from_xml(path, tags={'building': True})
    except InsufficientResponseError:
        return []
    polygons = features[features.geometry.geom_type.isin(['Polygon', 'MultiPolygon'])].to_crs(crs).geometry
    footprints: list[Polygon] = []
    for geometry in polygons:
        footprints.extend(getattr(geometry, 'geoms', [geometry]))
    return footprints
