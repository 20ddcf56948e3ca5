import numpy as np

from intentionnet_bringup.drive import line_of_sight
from intentionnet_planner.maplite import OccupancyMap


def make_grid():
    free = np.ones((40, 40), dtype=bool)
    free[:, 20] = False  # a wall at x = 2.0-2.1 m
    return OccupancyMap(map_id='room', resolution=0.1, origin=(0.0, 0.0), free=free, unknown=np.zeros_like(free))


def test_line_of_sight_is_blocked_by_a_wall_between_robot_and_goal():
    grid = make_grid()
    assert line_of_sight(grid, (0.5, 0.5), (1.8, 3.5))
    assert not line_of_sight(grid, (1.5, 1.0), (2.5, 1.0))
    assert not line_of_sight(grid, (0.5, 0.5), (5.0, 0.5))  # leaves the map
