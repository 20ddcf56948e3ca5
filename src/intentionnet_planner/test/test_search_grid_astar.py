"""Grid A* finds paths as short as Dijkstra's on the same 8-connected, no-corner-cutting graph."""

import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from intentionnet_planner.search.grid_astar import GridPlanner, NoPathError, PlanningError, grid_astar, path_length

MOVES = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def dijkstra_lengths(free: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Reference: scipy Dijkstra over every free cell, diagonal steps only past two free side cells."""
    rows, cols = free.shape
    index = np.arange(free.size).reshape(free.shape)
    sources, targets, weights = [], [], []
    for d_row, d_col in MOVES:
        for r in range(rows):
            for c in range(cols):
                r2, c2 = r + d_row, c + d_col
                if not (0 <= r2 < rows and 0 <= c2 < cols and free[r, c] and free[r2, c2]):
                    continue
                if d_row and d_col and not (free[r2, c] and free[r, c2]):
                    continue
                sources.append(index[r, c])
                targets.append(index[r2, c2])
                weights.append(math.sqrt(2.0) if d_row and d_col else 1.0)
    graph = coo_matrix((weights, (sources, targets)), shape=(free.size, free.size)).tocsr()
    return dijkstra(graph, indices=index[start]).reshape(free.shape)


def assert_valid_path(free: np.ndarray, cells: np.ndarray, start, goal) -> None:
    """Consecutive 8-neighbours, all free, no corner cutting, from start to goal."""
    assert tuple(cells[0]) == tuple(start) and tuple(cells[-1]) == tuple(goal)
    assert free[cells[:, 0], cells[:, 1]].all()
    steps = np.diff(cells, axis=0)
    assert (np.abs(steps).max(axis=1) == 1).all()
    for (r, c), (d_row, d_col) in zip(cells[:-1], steps, strict=True):
        if d_row and d_col:
            assert free[r + d_row, c] and free[r, c + d_col]


@pytest.mark.parametrize('seed', range(12))
def test_astar_cost_equals_dijkstra_on_random_grids(seed):
    rng = np.random.default_rng(seed)
    free = rng.random((36, 48)) > rng.uniform(0.15, 0.4)
    planner = GridPlanner(free)
    free_cells = np.argwhere(free)
    start = tuple(free_cells[rng.integers(len(free_cells))])
    reference = dijkstra_lengths(free, start)
    goals = [tuple(free_cells[i]) for i in rng.integers(len(free_cells), size=15)]
    for goal, cells in zip(goals, planner.paths_from(start, goals), strict=True):
        if math.isinf(reference[goal]):
            assert cells is None
            continue
        assert_valid_path(free, cells, start, goal)
        assert path_length(cells) == pytest.approx(reference[goal], rel=1e-4)


def test_grid_astar_reports_metres_at_the_resolution():
    free = np.ones((10, 10), dtype=bool)
    cells, cost = grid_astar(free, (0, 0), (9, 4), resolution=0.05)
    assert cost == pytest.approx((5 + 4 * math.sqrt(2.0)) * 0.05)
    assert len(cells) == 10


def test_no_corner_cutting_between_two_diagonal_walls():
    free = np.array([[True, False], [False, True]])
    with pytest.raises(NoPathError):
        grid_astar(free, (0, 0), (1, 1))


def test_unreachable_goal_raises_no_path_error():
    free = np.ones((8, 8), dtype=bool)
    free[:, 4] = False
    with pytest.raises(NoPathError, match='no path'):
        grid_astar(free, (0, 0), (7, 7))


def test_blocked_or_outside_cells_are_rejected_by_name():
    free = np.ones((5, 5), dtype=bool)
    free[2, 2] = False
    with pytest.raises(PlanningError, match=r'goal cell \(2, 2\) is not free'):
        grid_astar(free, (0, 0), (2, 2))
    with pytest.raises(PlanningError, match=r'start cell \(9, 0\) lies outside'):
        grid_astar(free, (9, 0), (1, 1))


def test_start_equals_goal_is_a_one_cell_path():
    cells, cost = grid_astar(np.ones((3, 3), dtype=bool), (1, 1), (1, 1))
    assert cells.tolist() == [[1, 1]] and cost == 0.0
