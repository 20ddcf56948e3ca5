"""GPS map layer: walkable filter, largest component, UTM projection, polylines, on real OSM extracts."""

import math
from pathlib import Path

import networkx as nx
import pytest

from intentionnet_planner.maplite import OsmError, is_walkable, load_gps_layer

ROOT = Path(__file__).resolve().parents[3]
OSM = ROOT.parent / 'shared' / 'data' / 'osm'


@pytest.fixture(scope='module')
def northwestern():
    """The real Northwestern campus extract, loaded once for the module."""
    return load_gps_layer(OSM / 'northwestern_nu.osm')


def _highways(layer) -> set[str]:
    kinds: set[str] = set()
    for _, _, data in layer.graph.edges(data=True):
        value = data['highway']
        kinds.update(value if isinstance(value, list) else [value])
    return kinds


def test_northwestern_is_a_walk_graph_in_utm_16n(northwestern):
    assert northwestern.crs == 'EPSG:32616'
    kinds = _highways(northwestern)
    assert {'footway', 'steps'} <= kinds
    assert not kinds & {'motorway', 'trunk', 'primary', 'secondary'}  # no sidewalk tags on those ways here
    assert nx.is_connected(northwestern.graph)
    assert northwestern.graph.number_of_edges() > 1000
    assert len(northwestern.buildings) > 400
    assert len(northwestern.walkways) == northwestern.graph.number_of_edges()


def test_edges_keep_their_polylines_in_metres(northwestern):
    bent = 0
    for u, v, data in northwestern.graph.edges(data=True):
        line = northwestern.edge_polyline(u, v)
        assert line[0] == pytest.approx(northwestern.node_xy(u), abs=1e-6)
        assert line[-1] == pytest.approx(northwestern.node_xy(v), abs=1e-6)
        assert data['length'] == pytest.approx(data['geometry'].length)
        bent += len(line) > 2
    assert bent > 100
    east, north = northwestern.node_xy(next(iter(northwestern.graph.nodes)))
    assert 440_000 < east < 450_000 and 4_650_000 < north < 4_660_000


def test_utm_round_trip_and_attach_splits_an_edge(northwestern):
    lat, lon = 42.0565, -87.6753
    east, north = northwestern.to_utm(lat, lon)
    assert northwestern.to_latlon(east, north) == pytest.approx((lat, lon), abs=1e-7)
    graph = northwestern.graph.copy()
    layer = type(northwestern)(graph=graph, crs=northwestern.crs)
    (u, v), _, gap = layer.nearest_edge_point(east, north)
    node, attach_gap = layer.attach('probe', east, north)
    assert attach_gap == pytest.approx(gap, abs=1.0) and gap < 50
    if node == 'probe':
        assert not graph.has_edge(u, v) and graph.has_edge(u, 'probe') and graph.has_edge('probe', v)
        assert graph.edges[u, 'probe']['length'] + graph.edges['probe', v]['length'] == pytest.approx(
            northwestern.graph.edges[u, v]['length'])
    assert nx.is_connected(graph)


@pytest.mark.parametrize(('tags', 'walkable'), [
    ({'highway': 'footway'}, True),
    ({'highway': 'steps'}, True),
    ({'highway': 'residential'}, True),
    ({'highway': ['footway', 'service']}, True),
    ({'highway': 'primary', 'sidewalk': 'both'}, True),
    ({'highway': 'primary'}, False),
    ({'highway': 'trunk', 'sidewalk': 'both'}, False),
    ({'highway': 'motorway'}, False),
    ({'highway': 'service', 'foot': 'no'}, False),
    ({'highway': 'service', 'access': 'private'}, False),
    ({'highway': 'service', 'access': 'private', 'foot': 'yes'}, True),
    ({'highway': 'pedestrian', 'area': 'yes'}, False),
    ({'building': 'yes'}, False),
    ({'railway': 'rail'}, False),
    ({'landuse': 'grass'}, False),
])
def test_walkable_filter(tags, walkable):
    assert is_walkable(tags) is walkable


def test_compressed_extract_loads_in_its_own_zone():
    layer = load_gps_layer(OSM / 'West-Oakland.osm.bz2')
    assert layer.crs == 'EPSG:32610'
    assert layer.graph.number_of_edges() > 10


def test_extract_without_walkable_ways_is_rejected(tmp_path):
    osm = tmp_path / 'parking.osm'
    osm.write_text('<?xml version="1.0"?><osm version="0.6">'
                   '<node id="1" lat="42.0" lon="-87.6"/><node id="2" lat="42.001" lon="-87.6"/>'
                   '<node id="3" lat="42.001" lon="-87.601"/>'
                   '<way id="1"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="1"/><tag k="building" v="yes"/></way>'
                   '<way id="2"><nd ref="1"/><nd ref="2"/><tag k="highway" v="motorway"/></way></osm>')
    with pytest.raises(OsmError, match=r'parking\.osm: no walkable ways'):
        load_gps_layer(osm)
    with pytest.raises(OsmError, match='OSM file not found'):
        load_gps_layer(tmp_path / 'missing.osm')


def test_demo_campus_filter_drops_roads_a_robot_must_not_walk():
    layer = load_gps_layer(ROOT / 'maps' / 'demo_campus' / 'campus.osm')
    names = {d.get('name') for _, _, d in layer.graph.edges(data=True)}
    assert {'South Walk', 'Sheridan Road', 'Deering Walk'} <= names
    assert not names & {'Lake Shore Drive', 'Loading Dock', 'Staff Lane', 'Metra', 'Plaza'}
    assert 'steps' in _highways(layer)
    assert math.isclose(layer.graph.edges[next(iter(layer.graph.edges))]['weight'],
                        layer.graph.edges[next(iter(layer.graph.edges))]['length'])
