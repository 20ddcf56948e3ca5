"""`intentionnet map check` on a bundle of real data (Willow Garage, NUS COM1, Northwestern OSM) and broken variants."""

import argparse
import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import ndimage

from intentionnet_planner.map_command import register
from intentionnet_planner.maplite import load_map_yaml

ROOT = Path(__file__).resolve().parents[3]
DATA = ROOT.parent / 'shared' / 'data'
WILLOW = DATA / 'occupancy' / 'willow_navigation_stage' / 'willow-full.yaml'
COM1 = DATA / 'occupancy' / 'nus_intention_net' / 'COM1_L1.jpg'
NORTHWESTERN = DATA / 'osm' / 'northwestern_nu.osm'


def intentionnet_map(*argv: str) -> int:
    """Run `intentionnet map ...` in process."""
    parser = argparse.ArgumentParser(prog='intentionnet')
    register(parser.add_subparsers())
    args = parser.parse_args(['map', *map(str, argv)])
    return args.func(args)


def _components(grid) -> list[np.ndarray]:
    """Cells of each 8-connected planning-free region, largest first."""
    labels, count = ndimage.label(grid.planning_free, structure=np.ones((3, 3)))
    sizes = ndimage.sum(np.ones_like(labels), labels, index=range(1, count + 1))
    return [np.argwhere(labels == 1 + i) for i in np.argsort(sizes)[::-1]]


def _far_apart(grid, cells: np.ndarray) -> tuple[list[float], list[float]]:
    """World positions of the westmost and eastmost cells of a region."""
    west, east = cells[np.argmin(cells[:, 1])], cells[np.argmax(cells[:, 1])]
    return [round(v, 3) for v in grid.cell_to_world(*west)], [round(v, 3) for v in grid.cell_to_world(*east)]


@pytest.fixture(scope='module')
def bundle(tmp_path_factory):
    """A valid site from real data: Willow Garage + COM1 (imported) joined by a linkway, doors on Northwestern."""
    from intentionnet_planner.maplite import cache, load_gps_layer

    root = tmp_path_factory.mktemp('real_site')
    assert intentionnet_map('import-floorplan', COM1, '--scale-points', '0,0,100,0,12.9', '--out',
                            root / 'floorplans', '--name', 'com1_l1') == 0
    willow = load_map_yaml(WILLOW)
    com1 = load_map_yaml(root / 'floorplans' / 'com1_l1.yaml')
    w_west, w_east = _far_apart(willow, _components(willow)[0])
    com1_regions = _components(com1)
    c_west, c_east = _far_apart(com1, com1_regions[0])
    c_mid = [round(v, 3) for v in com1.cell_to_world(*com1_regions[0][len(com1_regions[0]) // 2])]
    layer = load_gps_layer(NORTHWESTERN)
    cache.cached(root, 'gps', cache.file_digest([NORTHWESTERN]), lambda: layer)  # the bundle's first load reuses it
    footway_nodes = sorted({u for u, v, d in layer.graph.edges(data=True) if d['highway'] == 'footway'}, key=str)
    doors = (footway_nodes[0], footway_nodes[len(footway_nodes) // 2])
    door_a, door_b = (layer.to_latlon(*layer.node_xy(n)) for n in doors)
    manifest = {
        'name': 'real_data_site',
        'gps_layer': {'osm': str(NORTHWESTERN)},
        'local_maps': [{'id': 'willow', 'map': str(WILLOW), 'building': 'Willow', 'floor': 1},
                       {'id': 'com1_l1', 'map': 'floorplans/com1_l1.yaml', 'building': 'COM1', 'floor': 1}],
        'exits': [
            {'id': 'w_door', 'type': 'outdoors', 'map': 'willow', 'position': w_west, 'gps': list(door_a)},
            {'id': 'w_link', 'type': 'linkway', 'map': 'willow', 'position': w_east},
            {'id': 'c_link', 'type': 'linkway', 'map': 'com1_l1', 'position': c_west},
            {'id': 'c_stairs', 'type': 'stairs', 'map': 'com1_l1', 'position': c_mid},
            {'id': 'c_door', 'type': 'outdoors', 'map': 'com1_l1', 'position': c_east, 'gps': list(door_b)},
        ],
        'connections': [['w_link', 'c_link']],
    }
    (root / 'site.yaml').write_text(yaml.safe_dump(manifest))
    island = com1_regions[1][0]
    wall = np.argwhere(~com1.free & ~com1.unknown)[0]
    return {'root': root, 'manifest': manifest, 'island': list(com1.cell_to_world(*island)),
            'wall': list(com1.cell_to_world(*wall))}


def _check(path: Path, capsys) -> tuple[int, dict]:
    code = intentionnet_map('check', path, '--json')
    return code, json.loads(capsys.readouterr().out)


def _variant(bundle, name: str, change) -> Path:
    """site_<name>.yaml beside the valid one (sharing its cache) with one thing broken."""
    manifest = copy.deepcopy(bundle['manifest'])
    change(manifest, bundle)
    path = bundle['root'] / f'site_{name}.yaml'
    path.write_text(yaml.safe_dump(manifest))
    return path


def test_real_bundle_passes(bundle, capsys):
    code, result = _check(bundle['root'], capsys)
    assert code == 0, result['problems']
    summary = result['summary']
    assert summary['crs'] == 'EPSG:32616'
    assert summary['edge_kinds'] == {'intra': 1 + 3, 'inter_map': 1, 'inter_layer': 2}
    assert summary['placed_maps'] == ['com1_l1', 'willow']


def _exit(manifest, ident):
    return next(e for e in manifest['exits'] if e['id'] == ident)


BROKEN = {
    'wall': (lambda m, b: _exit(m, 'c_stairs').update(position=b['wall']), 'inside a wall or unknown space'),
    'outside': (lambda m, b: _exit(m, 'w_link').update(position=[-5.0, -5.0]), 'is outside map "willow"'),
    'unknown_map': (lambda m, b: _exit(m, 'c_stairs').update(map='com2'), '"map" "com2" is not a loaded local map'),
    'duplicate': (lambda m, b: m['exits'].append(dict(_exit(m, 'c_link'))), 'duplicate id "c_link"'),
    'unknown_key': (lambda m, b: _exit(m, 'w_door').update(colour='red'), 'unknown key "colour"'),
    'missing_file': (lambda m, b: m['local_maps'][1].update(map='floorplans/nothere.yaml'), 'cannot read map YAML'),
    'far_gps': (lambda m, b: _exit(m, 'c_door').update(gps=[42.05, -87.60]),
                'from the nearest walkable OSM way (limit 25 m)'),
    'unreachable': (lambda m, b: _exit(m, 'c_stairs').update(position=b['island']),
                    'map "com1_l1": Exits cannot reach each other'),
    'bad_connection': (lambda m, b: m['connections'].append(['w_link', 'nobody']), 'unknown Exit id "nobody"'),
    'duplicate_map': (lambda m, b: m['local_maps'].append(dict(m['local_maps'][0])), 'duplicate id "willow"'),
    'bad_floor': (lambda m, b: m['local_maps'][0].update(floor='ground'), '"floor" must be a number'),
    'bad_type': (lambda m, b: _exit(m, 'w_link').update(type='window'), '"type" must be one of stairs, linkway'),
}


@pytest.mark.parametrize('name', sorted(BROKEN))
def test_broken_variant_fails_with_its_message(bundle, capsys, name):
    change, message = BROKEN[name]
    code, result = _check(_variant(bundle, name, change), capsys)
    assert code == 1
    assert any(message in p for p in result['problems']), result['problems']


def test_every_problem_is_reported_at_once(bundle, capsys):
    def break_everything(manifest, b):
        for name in ('outside', 'unknown_key', 'far_gps', 'bad_connection', 'wall'):
            BROKEN[name][0](manifest, b)

    code, result = _check(_variant(bundle, 'all', break_everything), capsys)
    assert code == 1
    for name in ('outside', 'unknown_key', 'far_gps', 'bad_connection', 'wall'):
        assert any(BROKEN[name][1] in p for p in result['problems']), (name, result['problems'])


def test_osm_without_walkable_ways_is_a_problem(bundle, capsys, tmp_path):
    osm = tmp_path / 'buildings_only.osm'
    osm.write_text('<?xml version="1.0"?><osm version="0.6"><node id="1" lat="42.0" lon="-87.6"/>'
                   '<node id="2" lat="42.001" lon="-87.6"/><node id="3" lat="42.001" lon="-87.601"/>'
                   '<way id="1"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="1"/><tag k="building" v="yes"/>'
                   '</way></osm>')
    path = _variant(bundle, 'no_ways', lambda m, b: m['gps_layer'].update(osm=str(osm)))
    code, result = _check(path, capsys)
    assert code == 1 and any('no walkable ways' in p for p in result['problems'])


def test_human_readable_check_output(bundle, capsys):
    assert intentionnet_map('check', bundle['root']) == 0
    assert capsys.readouterr().out.startswith('OK real_data_site: 2 floor plans, 5 Exits')
    assert intentionnet_map('check', bundle['root'] / 'missing.yaml') == 1
    assert 'cannot read the site manifest' in capsys.readouterr().err
