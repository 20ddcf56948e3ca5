"""Site bundles: the shipped demo campus, placement in UTM, the connectivity graph, caching and edge weights."""

import filecmp
import math
import shutil
import time
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import yaml

from intentionnet_planner.maplite import SiteError, load_site, parse_place, write_map_yaml
from intentionnet_planner.maplite.demo_campus import LIBRARY_OFFSET_X, make_demo

ROOT = Path(__file__).resolve().parents[3]
DEMO = ROOT / 'maps' / 'demo_campus'


@pytest.fixture(scope='module')
def demo_copy(tmp_path_factory):
    """A writable copy of the shipped demo (edge weights and cache are written beside the manifest)."""
    folder = tmp_path_factory.mktemp('demo') / 'demo_campus'
    shutil.copytree(DEMO, folder, ignore=shutil.ignore_patterns('.cache', 'edge_weights.yaml'))
    return folder


def test_shipped_demo_is_what_the_script_draws(tmp_path):
    fresh = make_demo(tmp_path / 'demo_campus')
    for name in ('site.yaml', 'campus.osm', 'floorplans/lab_l1.pgm', 'floorplans/lab_l2.yaml', 'floorplans/lib_l1.pgm'):
        assert filecmp.cmp(fresh / name, DEMO / name, shallow=False), f'{name} differs: run intentionnet map make-demo'


def test_demo_has_three_kinds_of_edges(demo_copy):
    site = load_site(demo_copy)
    assert set(site.local_maps) == {'lab_l1', 'lab_l2', 'lib_l1'}
    kinds = {}
    for u, v, data in site.connectivity.edges(data=True):
        kinds.setdefault(data['kind'], []).append((u, v))
    assert len(kinds['intra']) == 10 + 1 + 3  # complete graphs of 5, 2 and 3 Exits
    assert sorted(map(sorted, kinds['inter_map'])) == sorted(map(sorted, site.connections))
    assert {e for pair in kinds['inter_layer'] for e in pair if e in site.exits} == {
        'lab_south_door', 'lab_north_door', 'lib_south_door', 'lib_east_door'}
    for u, v in kinds['intra']:
        straight = math.dist(site.exits[u].position, site.exits[v].position)
        assert straight - 1.0 <= site.connectivity.edges[u, v]['weight'] < 2.5 * straight + 5


def test_demo_placement_in_utm(demo_copy):
    site = load_site(demo_copy)
    lab, upper, library = (site.map_to_utm(m) for m in ('lab_l1', 'lab_l2', 'lib_l1'))
    assert abs(lab.yaw) < 1e-3 and upper == lab
    assert library.x - lab.x == pytest.approx(LIBRARY_OFFSET_X, abs=0.05)
    door = site.exits['lab_south_door']
    assert site.map_point_to_utm('lab_l1', *door.position) == pytest.approx(
        site.gps_layer.to_utm(*door.gps), abs=0.05)
    with pytest.raises(KeyError, match='unknown local map'):
        site.map_to_utm('nowhere')


def test_demo_routes_span_300_m_to_1_km(demo_copy):
    site = load_site(demo_copy)
    graph = site.routing_graph()
    lengths = nx.single_source_dijkstra_path_length(graph, 'lab_l2_stairs_w', weight='weight')
    far = max(v for n, v in lengths.items() if graph.nodes[n]['layer'] == 'utm')
    assert 300 <= far <= 1000 + 300
    assert nx.shortest_path_length(graph, 'lab_l2_stairs_w', 'lib_east_door', weight='weight') < 200
    path = nx.shortest_path(graph, 'lab_l2_stairs_e', 'lib_south_door', weight='weight')
    assert path[:3] == ['lab_l2_stairs_e', 'lab_l1_stairs_e', 'lab_l1_linkway']


def test_parse_place(demo_copy):
    site = load_site(demo_copy)
    assert parse_place(site, 'lab_l2:50,30') == parse_place(site, 'lab_l2:50.0,30.0')
    place = parse_place(site, 'gps:42.0565,-87.6775')
    assert place.layer == 'utm' and place.x == pytest.approx(site.gps_layer.to_utm(42.0565, -87.6775)[0])
    for bad, message in (('lab_l9:1,2', 'unknown map'), ('lab_l1:500,2', 'outside map'), ('lab_l1:1', 'expected')):
        with pytest.raises(ValueError, match=message):
            parse_place(site, bad)


def test_second_load_reads_the_cache(demo_copy):
    shutil.rmtree(demo_copy / '.cache', ignore_errors=True)
    start = time.perf_counter()
    cold = load_site(demo_copy)
    cold_s = time.perf_counter() - start
    names = sorted(p.name.split('-')[0] for p in (demo_copy / '.cache').glob('*.pkl'))
    assert names == ['gps', 'intra', 'intra', 'intra']
    start = time.perf_counter()
    warm = load_site(demo_copy)
    assert time.perf_counter() - start < cold_s
    assert nx.utils.edges_equal(cold.connectivity.edges, warm.connectivity.edges)


def test_changed_floor_plan_invalidates_its_cache(tmp_path):
    site_dir = tmp_path / 'site'
    shutil.copytree(DEMO, site_dir, ignore=shutil.ignore_patterns('.cache'))
    site = load_site(site_dir)
    assert site.connectivity.has_edge('lab_l2_stairs_w', 'lab_l2_stairs_e')
    free = site.local_maps['lab_l2'].grid.free.copy()
    free[170:220, 330:360] = False  # a wall across the corridor east of the crossing (rooms are dead ends)
    write_map_yaml(site_dir / 'floorplans', 'lab_l2', free, 0.1)
    with pytest.raises(SiteError, match=r'map "lab_l2": Exits cannot reach each other.*lab_l2_stairs_e \| lab_l2_st'):
        load_site(site_dir)


def test_walked_distances_update_the_edge_and_persist(demo_copy):
    site = load_site(demo_copy)
    astar = site.connectivity.edges['lab_south_door', 'lab_north_door']['astar_m']
    assert site.record_walked_distance('lab_south_door', 'lab_north_door', 40.0) == pytest.approx(40.0)
    assert site.record_walked_distance('lab_north_door', 'lab_south_door', 44.0) == pytest.approx(42.0)
    saved = yaml.safe_load((demo_copy / 'edge_weights.yaml').read_text())
    assert saved['edges'] == [{'exits': ['lab_north_door', 'lab_south_door'], 'mean_m': 42.0, 'walks': 2}]
    edge = load_site(demo_copy).connectivity.edges['lab_south_door', 'lab_north_door']
    assert edge['weight'] == pytest.approx(42.0) and edge['walks'] == 2 and edge['astar_m'] == pytest.approx(astar)
    with pytest.raises(KeyError, match='not an intra-map edge'):
        site.record_walked_distance('lab_l1_stairs_w', 'lab_l2_stairs_w', 10.0)
    with pytest.raises(ValueError, match='positive'):
        site.record_walked_distance('lab_south_door', 'lab_north_door', -3.0)
    (demo_copy / 'edge_weights.yaml').unlink()


def _indoor_site(tmp_path: Path, exits: list[dict], rotation_deg: float | None = None) -> Path:
    """A one-room floor plan with the given Exits and no GPS layer."""
    free = np.zeros((100, 200), bool)
    free[5:95, 5:195] = True
    write_map_yaml(tmp_path, 'room', free, 0.1)
    entry = {'id': 'room', 'map': 'room.yaml', 'building': 'X', 'floor': 0}
    if rotation_deg is not None:
        entry['rotation_deg'] = rotation_deg
    upper = {'id': 'upper', 'map': 'room.yaml', 'building': 'X', 'floor': 1}
    manifest = {'name': 'indoor', 'local_maps': [entry, upper], 'exits': exits, 'connections': []}
    (tmp_path / 'site.yaml').write_text(yaml.safe_dump(manifest))
    return tmp_path


def test_rigid_fit_from_two_doors_and_rotation_for_one(tmp_path):
    from intentionnet_planner.maplite import UtmProjection

    projection = UtmProjection.for_point(1.3, 103.77)  # NUS, zone 48N
    e0, n0 = projection.to_utm(1.2950, 103.7730)
    yaw = math.radians(30.0)

    def gps(x, y):
        return list(projection.to_latlon(e0 + math.cos(yaw) * x - math.sin(yaw) * y,
                                         n0 + math.sin(yaw) * x + math.cos(yaw) * y))

    doors = [{'id': 'a', 'type': 'outdoors', 'map': 'room', 'position': [1.0, 1.0], 'gps': gps(1.0, 1.0)},
             {'id': 'b', 'type': 'outdoors', 'map': 'room', 'position': [18.0, 8.0], 'gps': gps(18.0, 8.0)}]
    site = load_site(_indoor_site(tmp_path / 'two', doors))
    pose = site.map_to_utm('room')
    assert pose.yaw == pytest.approx(yaw, abs=1e-4)
    assert (pose.x, pose.y) == pytest.approx((e0, n0), abs=0.01)
    assert site.map_to_utm('upper') == pose  # same building, no door of its own
    one = load_site(_indoor_site(tmp_path / 'one', doors[:1], rotation_deg=30.0)).map_to_utm('room')
    assert one.yaw == pytest.approx(yaw) and (one.x, one.y) == pytest.approx((e0, n0), abs=0.01)
    doors[1]['gps'] = gps(60.0, 8.0)  # 42 m off: the floor plan and the gps disagree
    with pytest.raises(SiteError, match='disagree with their positions on the floor plan'):
        load_site(_indoor_site(tmp_path / 'bad', doors))
