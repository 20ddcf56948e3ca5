"""`intentionnet map import-floorplan`, `render` and `make-demo` on real pictures and the demo site."""

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from intentionnet_planner.map_command import register
from intentionnet_planner.maplite import load_map_yaml, load_site
from intentionnet_planner.maplite.floorplan_import import ScalePoints
from intentionnet_planner.maplite.render import figure_frames

ROOT = Path(__file__).resolve().parents[3]
COM1 = ROOT.parent / 'shared' / 'data' / 'occupancy' / 'nus_intention_net' / 'COM1_L1.jpg'
DEEPFLOORPLAN = ROOT.parent / 'shared' / 'data' / 'floorplans' / 'deepfloorplan_45719584.jpg'


def intentionnet_map(*argv) -> int:
    """Run `intentionnet map ...` in process."""
    parser = argparse.ArgumentParser(prog='intentionnet')
    register(parser.add_subparsers())
    args = parser.parse_args(['map', *map(str, argv)])
    return args.func(args)


def _pixel_free(grid, x_px: int, y_px: int) -> bool:
    """Free state of an image pixel (x right, y down) in a grid whose rows are flipped."""
    return bool(grid.free[grid.shape[0] - 1 - y_px, x_px])


def test_com1_corridors_free_rooms_and_text_occupied(tmp_path, capsys):
    code = intentionnet_map('import-floorplan', COM1, '--scale-points', '0,0,100,0,12.9', '--out', tmp_path, '--json')
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    assert result['resolution'] == pytest.approx(0.129)
    grid = load_map_yaml(tmp_path / 'COM1_L1.yaml', robot_radius=0.0)
    assert grid.shape == (580, 997) and grid.resolution == pytest.approx(0.129)
    assert _pixel_free(grid, 520, 300) and _pixel_free(grid, 480, 350)      # lobby corridor (white)
    assert not _pixel_free(grid, 470, 130)                                   # pink research lab
    assert not _pixel_free(grid, 560, 250)                                   # turquoise AHU room
    assert not _pixel_free(grid, 490, 330)                                   # the word "Lobby"
    assert sorted(p.name for p in tmp_path.iterdir()) == ['COM1_L1.pgm', 'COM1_L1.yaml']


def test_threshold_is_tunable_and_outside_can_be_unknown(tmp_path):
    assert intentionnet_map('import-floorplan', COM1, '--scale-points', '0,0,100,0,12.9', '--out', tmp_path,
                            '--name', 'strict') == 0
    assert intentionnet_map('import-floorplan', COM1, '--scale-points', '0,0,100,0,12.9', '--out', tmp_path,
                            '--name', 'loose', '--threshold', '0.5') == 0
    strict, loose = (load_map_yaml(tmp_path / f'{n}.yaml', robot_radius=0.0) for n in ('strict', 'loose'))
    assert loose.free.sum() > strict.free.sum()
    assert _pixel_free(loose, 560, 250)  # the light turquoise room passes a low threshold
    assert intentionnet_map('import-floorplan', COM1, '--scale-points', '0,0,100,0,12.9', '--out', tmp_path,
                            '--name', 'inside', '--outside-unknown') == 0
    inside = load_map_yaml(tmp_path / 'inside.yaml', robot_radius=0.0)
    assert inside.unknown[0, 0] and inside.free.sum() < strict.free.sum()


def test_architectural_plan_imports(tmp_path):
    width = Image.open(DEEPFLOORPLAN).size[0]
    assert intentionnet_map('import-floorplan', DEEPFLOORPLAN, '--scale-points', f'0,0,{width},0,15',
                            '--out', tmp_path, '--name', 'flat') == 0
    grid = load_map_yaml(tmp_path / 'flat.yaml')
    assert 0.05 < grid.free.mean() < 0.95


def test_bad_import_arguments_fail_clearly(tmp_path, capsys):
    assert intentionnet_map('import-floorplan', COM1, '--scale-points', '0,0,0,0,5', '--out', tmp_path) == 1
    assert 'the two points must differ' in capsys.readouterr().err
    assert intentionnet_map('import-floorplan', tmp_path / 'none.png', '--scale-points', '0,0,1,0,5',
                            '--out', tmp_path) == 1
    assert 'image file not found' in capsys.readouterr().err
    black = tmp_path / 'black.png'
    Image.fromarray(np.zeros((20, 20), np.uint8)).save(black)
    assert intentionnet_map('import-floorplan', black, '--scale-points', '0,0,10,0,1', '--out', tmp_path / 'o') == 1
    assert 'nothing would be free' in capsys.readouterr().err
    assert not (tmp_path / 'o').exists()
    with pytest.raises(ValueError, match='expected X1,Y1,X2,Y2,METRES'):
        ScalePoints.parse('1,2,3')


def test_render_places_the_ground_floors_and_draws_the_upper_one_beside(tmp_path, capsys):
    site_dir = tmp_path / 'demo'
    shutil.copytree(ROOT / 'maps' / 'demo_campus', site_dir, ignore=shutil.ignore_patterns('.cache'))
    site = load_site(site_dir)
    frames = figure_frames(site)
    assert frames['lab_l1'] == site.map_to_utm('lab_l1') and frames['lib_l1'] == site.map_to_utm('lib_l1')
    assert frames['lab_l2'] != site.map_to_utm('lab_l2')
    out = tmp_path / 'site.png'
    assert intentionnet_map('render', site_dir, '--out', out, '--dpi', '60') == 0
    picture = np.asarray(Image.open(out).convert('RGB'))
    assert picture.shape[0] > 200 and picture.shape[1] > 300
    cyan = (picture[..., 0] < 80) & (picture[..., 1] > 150) & (picture[..., 2] > 150)
    assert cyan.sum() > 50  # inter-map edges drawn


def test_make_demo_writes_a_valid_site(tmp_path, capsys):
    assert intentionnet_map('make-demo', '--out', tmp_path / 'campus') == 0
    assert 'site demo_campus with 3 floor plans and 10 Exits' in capsys.readouterr().out
    assert intentionnet_map('make-demo', '--out', tmp_path / 'campus') == 0  # rewrites in place
    assert sorted(p.name for p in tmp_path.iterdir()) == ['campus']


def test_no_demo_path_runs_through_a_building():
    from shapely.geometry import LineString, box

    from intentionnet_planner.maplite.demo_campus import BUILDINGS, WAYS

    blocks = {name: box(*bounds) for name, bounds in BUILDINGS}
    crossings = [(tags.get('name', tags['highway']), name) for tags, points in WAYS if 'highway' in tags
                 for name, block in blocks.items() if LineString(points).intersection(block).length > 0.0]
    assert crossings == []
