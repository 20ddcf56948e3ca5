"""OccupancyMap and the map_server loader, on hand-made images and real maps."""

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from intentionnet_planner.maplite import MapFileError, OccupancyMap, load_map_yaml, write_map_yaml

DATA = Path(__file__).resolve().parents[3].parent / 'shared' / 'data'


def _write(tmp_path: Path, pixels: np.ndarray, mode: str, **meta) -> Path:
    """Save an image and a map_server YAML for it."""
    Image.fromarray(pixels, mode=mode).save(tmp_path / 'm.png')
    meta = {'image': 'm.png', 'resolution': 0.5, 'origin': [-1.0, 2.0, 0.0], **meta}
    (tmp_path / 'm.yaml').write_text(yaml.safe_dump(meta))
    return tmp_path / 'm.yaml'


def test_rows_are_flipped_and_cells_map_to_metres(tmp_path):
    pixels = np.full((4, 6), 255, np.uint8)
    pixels[0, 5] = 0  # top-right pixel of the image is occupied
    grid = load_map_yaml(_write(tmp_path, pixels, 'L'), robot_radius=0.0)
    assert grid.shape == (4, 6)
    assert not grid.free[3, 5] and grid.free[0, 5]
    assert grid.cell_to_world(3, 5) == pytest.approx((1.75, 3.75))
    assert grid.world_to_cell(*grid.cell_to_world(3, 5)) == (3, 5)
    assert not grid.is_free(1.6, 3.9) and grid.is_free(1.6, 2.1)
    assert grid.width_m == 3.0 and grid.height_m == 2.0
    assert not grid.contains(-1.1, 2.5) and grid.contains(1.9, 3.9)


def test_trinary_thresholds_negate_and_alpha(tmp_path):
    grey = np.array([[255, 205, 0, 255]], np.uint8)
    grid = load_map_yaml(_write(tmp_path, grey, 'L'), robot_radius=0.0)
    assert grid.free[0].tolist() == [True, False, False, True]
    assert grid.unknown[0].tolist() == [False, True, False, False]
    negated = load_map_yaml(_write(tmp_path, grey, 'L', negate=1), robot_radius=0.0)
    assert negated.free[0].tolist() == [False, False, True, False]
    alpha = np.array([[255, 255, 255, 0]], np.uint8)
    rgba = np.stack([grey, grey, grey, alpha], axis=2)
    grid = load_map_yaml(_write(tmp_path, rgba, 'RGBA'), robot_radius=0.0)
    # map_server averages alpha into the shade in trinary mode: opaque 205 grey turns free
    assert grid.free[0].tolist() == [True, True, False, False]
    assert grid.unknown[0].tolist() == [False, False, False, True]


def test_inflation_keeps_robot_radius_from_walls(tmp_path):
    pixels = np.zeros((21, 40), np.uint8)
    pixels[5:16, :] = 255  # an 11-cell (1.1 m) corridor at 0.1 m/px
    path = _write(tmp_path, pixels, 'L', resolution=0.1)
    grid = load_map_yaml(path, robot_radius=0.35)
    corridor_rows = np.nonzero(grid.planning_free[:, 20])[0]
    assert corridor_rows.tolist() == [9, 10, 11]
    assert not load_map_yaml(path, robot_radius=0.6).planning_free.any()


def test_unknown_is_not_planning_free(tmp_path):
    pixels = np.full((20, 20), 205, np.uint8)
    grid = load_map_yaml(_write(tmp_path, pixels, 'L', resolution=0.1), robot_radius=0.0)
    assert grid.unknown.all() and not grid.planning_free.any()


def test_bad_yaml_names_file_and_key(tmp_path):
    (tmp_path / 'bad.yaml').write_text('image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\n')
    with pytest.raises(MapFileError, match=r'bad\.yaml: "resolution" must be a positive'):
        load_map_yaml(tmp_path / 'bad.yaml')
    (tmp_path / 'nokey.yaml').write_text('image: x.pgm\nresolushun: 1\n')
    with pytest.raises(MapFileError, match=r'missing key "resolution".*missing key "origin".*unknown key "resolushun"'):
        load_map_yaml(tmp_path / 'nokey.yaml')
    (tmp_path / 'noimg.yaml').write_text('image: x.pgm\nresolution: 1\norigin: [0, 0, 0]\n')
    with pytest.raises(MapFileError, match=r'x\.pgm: image file not found'):
        load_map_yaml(tmp_path / 'noimg.yaml')


def test_write_then_load_round_trips(tmp_path):
    free = np.zeros((30, 50), bool)
    free[3:20, 4:40] = True
    path = write_map_yaml(tmp_path / 'out', 'plan', free, 0.1, origin=(1.0, -2.0))
    grid = load_map_yaml(path, robot_radius=0.0)
    assert np.array_equal(grid.free, free)
    assert grid.origin == (1.0, -2.0)
    assert sorted(p.name for p in (tmp_path / 'out').iterdir()) == ['plan.pgm', 'plan.yaml']


def test_real_willow_garage_map():
    grid = load_map_yaml(DATA / 'occupancy' / 'willow_navigation_stage' / 'willow-full.yaml')
    assert grid.shape == (526, 584)
    assert 0.2 < grid.free.mean() < 0.9
    assert grid.planning_free.sum() < grid.free.sum()


def test_real_nus_floor_plan_is_rgba_with_coloured_rooms_occupied():
    grid = load_map_yaml(DATA / 'occupancy' / 'nus_intention_net' / 'COM1_L1.yaml')
    assert grid.shape == (580, 997)
    assert 0.05 < grid.free.mean() < 0.8
    assert grid.planning_free.any()


def test_line_of_sight_is_blocked_by_a_wall_between_two_points():
    free = np.ones((40, 40), dtype=bool)
    free[:, 20] = False  # a wall at x = 2.0-2.1 m
    grid = OccupancyMap(map_id='room', resolution=0.1, origin=(0.0, 0.0), free=free, unknown=np.zeros_like(free))
    assert grid.line_of_sight((0.5, 0.5), (1.8, 3.5))
    assert not grid.line_of_sight((1.5, 1.0), (2.5, 1.0))
    assert not grid.line_of_sight((0.5, 0.5), (5.0, 0.5))  # leaves the map
