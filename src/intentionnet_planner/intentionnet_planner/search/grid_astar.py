"""Grid A* on floor plans: 8-connected, octile heuristic, no corner cutting, run by libtcod's compiled pathfinder."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

SQRT2 = math.sqrt(2.0)
# libtcod keeps distances in int32: step costs are scaled integers, as large as the grid allows.
_INT32_BUDGET = 2**31 - 1
_MAX_CARDINAL_COST = 10_000


class PlanningError(ValueError):
    """A plan cannot be made; the message says which input is wrong and why."""


class NoPathError(PlanningError):
    """The goal cannot be reached from the start on this grid."""


def step_costs(free_cells: int) -> tuple[int, int]:
    """Integer (cardinal, diagonal) costs: the finest ratio to sqrt(2) whose worst path still fits int32."""
    cardinal = int(min(_MAX_CARDINAL_COST, _INT32_BUDGET // (max(free_cells, 1) * 2)))
    if cardinal < 2:
        raise PlanningError(f'grid with {free_cells} free cells is too large for int32 path costs')
    return cardinal, round(cardinal * SQRT2)


def path_length(cells: np.ndarray) -> float:
    """Exact octile length of a cell path, in cells (cardinal 1, diagonal sqrt 2)."""
    if len(cells) < 2:
        return 0.0
    diagonal = np.abs(np.diff(cells, axis=0)).sum(axis=1) == 2
    return float((len(cells) - 1 - diagonal.sum()) + SQRT2 * diagonal.sum())


class GridPlanner:
    """One floor plan's search graph, built once and reused for every A* query on it."""

    def __init__(self, free: np.ndarray):
        import tcod.path

        if free.ndim != 2 or free.dtype != bool:
            raise PlanningError(f'free must be a 2-D bool array, got {free.ndim}-D {free.dtype}')
        self.free = np.ascontiguousarray(free)
        self.cardinal, self.diagonal = step_costs(int(self.free.sum()))
        enter_cost = self.free.astype(np.int8)
        self._graph = tcod.path.CustomGraph(self.free.shape)
        padded = np.pad(self.free, 1)
        rows, cols = self.free.shape
        for d_row in (-1, 0, 1):
            for d_col in (-1, 0, 1):
                if d_row == d_col == 0:
                    continue
                if d_row and d_col:  # a diagonal step needs both side cells free: no squeezing past corners
                    side_ok = (padded[1 + d_row:rows + 1 + d_row, 1:cols + 1]
                               & padded[1:rows + 1, 1 + d_col:cols + 1 + d_col])
                    self._graph.add_edge((d_row, d_col), self.diagonal, cost=enter_cost,
                                         condition=side_ok.astype(np.int8))
                else:
                    self._graph.add_edge((d_row, d_col), self.cardinal, cost=enter_cost)
        self._graph.set_heuristic(cardinal=self.cardinal, diagonal=self.diagonal)

    def check_cell(self, cell: Sequence[int], what: str) -> tuple[int, int]:
        """The cell as a tuple, or a clear error when it is off the grid or blocked."""
        row, col = int(cell[0]), int(cell[1])
        if not (0 <= row < self.free.shape[0] and 0 <= col < self.free.shape[1]):
            raise PlanningError(f'{what} cell ({row}, {col}) lies outside the {self.free.shape} grid')
        if not self.free[row, col]:
            raise PlanningError(f'{what} cell ({row}, {col}) is not free')
        return row, col

    def paths_from(self, start_rc: Sequence[int], goals_rc: Sequence[Sequence[int]]) -> list[np.ndarray | None]:
        """A* from one start to each goal, sharing the search frontier; None where a goal is unreachable."""
        import tcod.path

        start = self.check_cell(start_rc, 'start')
        goals = [self.check_cell(goal, 'goal') for goal in goals_rc]
        pathfinder = tcod.path.Pathfinder(self._graph)
        pathfinder.add_root(start)
        paths: list[np.ndarray | None] = []
        for goal in goals:
            cells = pathfinder.path_to(goal).astype(np.int64)
            paths.append(cells if tuple(cells[0]) == start else None)  # libtcod answers [goal] alone
        return paths

    def path(self, start_rc: Sequence[int], goal_rc: Sequence[int]) -> np.ndarray:
        """Cells (N x 2, row/col) of a shortest path; NoPathError when the goal is unreachable."""
        (cells,) = self.paths_from(start_rc, [goal_rc])
        if cells is None:
            raise NoPathError(f'no path from cell {tuple(start_rc)} to cell {tuple(goal_rc)}')
        return cells


def grid_astar(free: np.ndarray, start_rc: Sequence[int], goal_rc: Sequence[int],
               resolution: float = 1.0) -> tuple[np.ndarray, float]:
    """Shortest 8-connected path on a bool grid: (cells N x 2, length in metres at `resolution` m/cell)."""
    cells = GridPlanner(free).path(start_rc, goal_rc)
    return cells, path_length(cells) * resolution
