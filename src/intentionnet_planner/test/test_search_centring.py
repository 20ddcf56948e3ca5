"""Floor-plan paths are pulled off the walls, as the routes the controllers learnt from, and never nearer to one."""

import numpy as np
from corridor_maps import corridor_map

from intentionnet_planner.search import centring
from intentionnet_planner.search.centring import centred_path, clearance_at
from intentionnet_planner.search.floor_plan import FloorPlanSearch

# A 5 m wide L: A* cuts the inner corner along the inflation's edge.
WIDE_L = [(0, 0, 20, 5), (15, 0, 20, 20)]
START, GOAL = (1.0, 2.5), (17.5, 19.0)


def clearances(grid, polyline: np.ndarray) -> np.ndarray:
    """Clearance along a path on the grid."""
    return clearance_at(np.asarray(polyline, float), grid.clearance(), grid.resolution, grid.origin)


def test_a_centred_path_keeps_its_ends_and_stays_off_the_walls():
    grid = corridor_map(WIDE_L)
    (hugging,) = FloorPlanSearch(grid, 1.0).paths(START, [GOAL])
    (centred,) = FloorPlanSearch(grid, 1.0, centre_clearance_m=1.1).paths(START, [GOAL])
    np.testing.assert_allclose(centred[[0, -1]], hugging[[0, -1]])
    assert clearances(grid, hugging).min() < 0.5                # along the inner corner at the robot radius
    assert np.percentile(clearances(grid, centred), 5) > 1.0    # pulled out to the wanted clearance
    assert clearances(grid, centred).min() >= clearances(grid, hugging).min() - grid.resolution


def test_no_centring_leaves_the_a_star_path():
    grid = corridor_map(WIDE_L)
    (plain,) = FloorPlanSearch(grid, 1.0).paths(START, [GOAL])
    (zero,) = FloorPlanSearch(grid, 1.0, centre_clearance_m=0.0).paths(START, [GOAL])
    np.testing.assert_array_equal(plain, zero)


def test_a_band_that_would_come_nearer_a_wall_is_not_used(monkeypatch):
    grid = corridor_map(WIDE_L)
    (hugging,) = FloorPlanSearch(grid, 1.0).paths(START, [GOAL])
    through_the_wall = np.array([START, (19.9, 0.1), GOAL])
    monkeypatch.setattr(centring, 'relax', lambda *args, **kwargs: through_the_wall)
    kept = centred_path(hugging, grid.clearance(), grid.resolution, grid.origin, 1.1)
    np.testing.assert_array_equal(kept, hugging)
