"""LPE images: robot-centred, heading up, occupancy background, past path red, planned path blue."""

import math

import numpy as np
from corridor_maps import corridor_map

from intentionnet_common.geometry import Pose2D
from intentionnet_planner.intentions.lpe import render_lpe

# A 2 m wide north-south corridor with a branch to the west at y = 20..22.
CORRIDOR = corridor_map([(14, 0, 16, 30), (0, 20, 15, 22)], size_m=30.0)


def is_colour(image: np.ndarray, rgb) -> np.ndarray:
    """Pixels that are (close to) one colour."""
    return (np.abs(image.astype(int) - np.array(rgb)).sum(axis=2) < 60)


def test_heading_up_crop_shows_walls_beside_the_robot_and_the_branch_ahead_on_the_left():
    image = render_lpe(CORRIDOR, Pose2D(15.0, 15.0, math.pi / 2), None, None, size_px=112, width_m=20.0)
    assert image.shape == (112, 112, 3) and image.dtype == np.uint8
    white = is_colour(image, (255, 255, 255))
    centre_row = white[56]
    assert centre_row[50:62].all() and not centre_row[:45].any() and not centre_row[67:].any()  # 2 m of corridor
    branch_row = white[56 - int(6.0 * 112 / 20.0)]  # 6 m ahead: the branch opens on the robot's left only
    assert branch_row[:50].all() and not branch_row[67:].any()


def test_the_same_view_from_another_heading_is_the_same_image():
    north = render_lpe(CORRIDOR, Pose2D(15.0, 15.0, math.pi / 2), None, None)
    rotated = corridor_map([(0, 14, 30, 16), (20, 15, 22, 30)], size_m=30.0)  # corridor along x, branch to +y
    east = render_lpe(rotated, Pose2D(15.0, 15.0, 0.0), None, None)
    assert (north != east).any(axis=2).mean() < 0.01


def test_past_path_is_red_behind_and_planned_path_blue_ahead_turning_left():
    past = np.array([[15.0, 5.0], [15.0, 15.0]])
    planned = np.array([[15.0, 15.0], [15.0, 21.0], [5.0, 21.0]])
    image = render_lpe(CORRIDOR, Pose2D(15.0, 15.0, math.pi / 2), past, planned)
    red_rows, _ = np.nonzero(is_colour(image, (255, 0, 0)))
    blue_rows, blue_cols = np.nonzero(is_colour(image, (0, 0, 255)))
    assert red_rows.min() >= 54 and red_rows.size > 50
    assert blue_rows.max() <= 58 and blue_cols.min() < 20 and blue_cols.max() <= 60


def test_no_map_gives_a_grey_background_with_the_paths():
    image = render_lpe(None, Pose2D(0.0, 0.0, 0.0), None, np.array([[0.0, 0.0], [10.0, 0.0]]))
    assert is_colour(image, (128, 128, 128)).mean() > 0.9 and is_colour(image, (0, 0, 255)).any()


def test_outdoors_buildings_are_occupied_and_walkways_free():
    import shapely

    from intentionnet_planner.intentions.lpe import GpsBackground

    outdoors = GpsBackground([shapely.box(-20.0, 6.0, 20.0, 30.0)], [shapely.LineString([(0.0, -50.0), (0.0, 5.0)])])
    image = render_lpe(outdoors, Pose2D(0.0, 0.0, math.pi / 2), None, None)  # facing north, building 6 m ahead
    black, white = is_colour(image, (0, 0, 0)), is_colour(image, (255, 255, 255))
    assert black[:20].all() and not black[30:].any()  # 6 m ahead = 33.6 px above the centre row
    assert white[40:, 50:62].all() and not white[40:, :40].any()
