"""Shared fixtures: headless MuJoCo and a small floor plan with rooms and a corridor."""

import os

os.environ.setdefault('MUJOCO_GL', 'egl')

import numpy as np
import pytest

from intentionnet_planner.maplite import OccupancyMap


def make_floor_plan(map_id: str = 'plan') -> OccupancyMap:
    """20 x 12 m at 0.1 m/px: outer walls, a wall across x = 10 m with a 1.6 m door at y = 6 m, a pillar."""
    rows, cols = 120, 200
    free = np.ones((rows, cols), bool)
    free[:2, :] = free[-2:, :] = free[:, :2] = free[:, -2:] = False
    free[:, 99:101] = False
    free[52:68, 99:101] = True       # the door (y 5.2 - 6.8 m)
    free[20:30, 150:160] = False     # a pillar at x 15-16 m, y 2-3 m
    return OccupancyMap(map_id=map_id, resolution=0.1, origin=(0.0, 0.0), free=free,
                        unknown=np.zeros_like(free))


@pytest.fixture(scope='module')
def floor_plan() -> OccupancyMap:
    return make_floor_plan()
