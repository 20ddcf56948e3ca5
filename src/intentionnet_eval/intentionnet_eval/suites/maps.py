"""The evaluation worlds, drawn by code so they are exact and reproducible: Table 1's five hand-sketched task
maps, Table 2's 2.5 m corridor, and Table 3's office with the planner's wrong maps (no obstacles, scaled,
hand-drawn sketch)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

RESOLUTION_M = 0.1
PLANNING_RADIUS_M = 0.45    # the planner keeps paths this far from walls (Spot is 1.1 x 0.5 m)


class Canvas:
    """An occupancy grid being drawn: everything blocked until carved free (row 0 at the bottom)."""

    def __init__(self, width_m: float, height_m: float, resolution: float = RESOLUTION_M):
        self.resolution = resolution
        self.free = np.zeros((round(height_m / resolution), round(width_m / resolution)), dtype=bool)

    def _cells(self, x0: float, y0: float, x1: float, y1: float) -> tuple[slice, slice]:
        r = self.resolution
        return (slice(max(0, round(min(y0, y1) / r)), round(max(y0, y1) / r)),
                slice(max(0, round(min(x0, x1) / r)), round(max(x0, x1) / r)))

    def room(self, x0: float, y0: float, x1: float, y1: float) -> Canvas:
        """Carve a free rectangle."""
        self.free[self._cells(x0, y0, x1, y1)] = True
        return self

    def wall(self, x0: float, y0: float, x1: float, y1: float) -> Canvas:
        """Block a rectangle (pillars, partitions, furniture drawn on the plan)."""
        self.free[self._cells(x0, y0, x1, y1)] = False
        return self

    def corridor(self, points: Sequence[tuple[float, float]], width_m: float) -> Canvas:
        """Carve a corridor of the given width along a polyline (square ends, round joints)."""
        import cv2

        canvas = np.zeros(self.free.shape, np.uint8)
        pixels = np.round(np.asarray(points, float) / self.resolution).astype(np.int32)
        thickness = max(1, round(width_m / self.resolution))
        cv2.polylines(canvas, [pixels.reshape(-1, 1, 2)], False, 1, thickness=thickness, lineType=cv2.LINE_8)
        self.free |= canvas.astype(bool)
        return self

    def grid(self, map_id: str):
        """The finished OccupancyMap (a one-cell wall frames the map)."""
        from intentionnet_planner.maplite.occupancy import OccupancyMap

        free = self.free.copy()
        free[[0, -1], :] = False
        free[:, [0, -1]] = False
        return OccupancyMap(map_id, self.resolution, (0.0, 0.0), free, np.zeros_like(free), PLANNING_RADIUS_M)


@dataclass(frozen=True)
class Task:
    """A world, the waypoints a route visits in order, and furniture placed in the world as simulator obstacles.

    `grid` is the accurate plan (furniture drawn on it); `walls` is what the simulator extrudes (the furniture
    is added as obstacle bodies instead).
    """

    name: str
    description: str
    grid: object
    waypoints: tuple[tuple[float, float], ...]
    obstacles: tuple[dict, ...] = field(default_factory=tuple)
    walls: object = None

    @property
    def world_grid(self):
        """The grid the simulator builds walls from."""
        return self.walls if self.walls is not None else self.grid

    @property
    def scenario(self) -> dict:
        """The simulator scenario of the furniture."""
        return {'obstacles': [dict(o) for o in self.obstacles]}


# ---- Table 1: five hand-sketched task maps of increasing difficulty ---------------------------------------
def task_a() -> Task:
    """(a) A wide corridor of a few smooth, gentle curves."""
    xs = np.linspace(3, 57, 120)
    points = [(x, 15 + 5 * math.sin(2 * math.pi * (x - 3) / 36)) for x in xs]
    canvas = Canvas(60, 30).corridor(points, 4.0)
    return Task('a', 'gentle curves, 4 m corridor', canvas.grid('task_a'), (points[0], points[-1]))


def task_b() -> Task:
    """(b) 2.5 m corridors with right-angle turns both ways."""
    points = [(3, 3), (35, 3), (35, 15), (8, 15), (8, 27), (40, 27)]
    canvas = Canvas(45, 30).corridor(points, 2.5)
    return Task('b', 'right-angle turns, 2.5 m corridors', canvas.grid('task_b'), tuple(points[::1]))


def task_c() -> Task:
    """(c) A long tour through a maze of corridors: 3- and 4-way junctions, many turns, 2.4 m wide."""
    canvas = Canvas(52, 40)
    for y in (4, 16, 28):
        canvas.corridor([(4, y), (48, y)], 2.4)
    for x in (4, 18, 34, 48):
        canvas.corridor([(x, 4), (x, 28)], 2.4)
    canvas.corridor([(18, 28), (18, 36), (34, 36), (34, 28)], 2.4)
    tour = ((4, 4), (48, 4), (48, 16), (18, 16), (18, 36), (34, 36), (34, 4), (4, 4), (4, 28), (48, 28), (48, 16))
    return Task('c', 'maze tour, junctions and many turns', canvas.grid('task_c'), tour)


def task_d() -> Task:
    """(d) Rooms off a corridor through 1.4 m doors: in, out, across and back."""
    canvas = Canvas(44, 22).room(2, 9.5, 42, 12.5)
    for x0 in (3, 13, 23, 33):
        canvas.room(x0, 14, x0 + 8, 20).room(x0 + 3.3, 12, x0 + 4.7, 14.5)   # north rooms and doors
        canvas.room(x0, 2, x0 + 8, 8).room(x0 + 3.3, 7.5, x0 + 4.7, 10)      # south rooms and doors
    tour = ((3, 11), (7, 17), (7, 11), (17, 5), (17, 11), (27, 17), (37, 5), (37, 11), (41, 11))
    return Task('d', 'rooms through 1.4 m doors', canvas.grid('task_d'), tour)


def task_e() -> Task:
    """(e) A long route through a cluttered hall and corridors: pillars on the plan, furniture in the world too."""
    canvas = Canvas(50, 36).room(2, 2, 34, 34).corridor([(34, 6), (47, 6), (47, 30), (34, 30)], 2.5)
    for x in range(8, 32, 8):
        for y in range(8, 32, 8):
            canvas.wall(x - 0.4, y - 0.4, x + 0.4, y + 0.4)
    rng = np.random.default_rng(5)
    furniture = []
    for index in range(14):
        kind = ('box', 'table', 'chair', 'shelf')[index % 4]
        x, y = rng.uniform(5, 31), rng.uniform(5, 31)
        if min(abs(x - gx) for gx in (8, 16, 24)) < 1.6 and min(abs(y - gy) for gy in (8, 16, 24)) < 1.6:
            x += 2.0
        furniture.append({'name': f'furniture_{index}', 'kind': kind, 'position': [float(x), float(y)],
                          'yaw': float(rng.uniform(0, math.pi))})
    tour = ((4, 4), (30, 4), (30, 12), (4, 12), (4, 20), (30, 20), (30, 30), (4, 30), (46, 30), (46, 6), (35, 6))
    return Task('e', 'cluttered hall, long route', with_obstacles(canvas.grid('task_e'), furniture), tour,
                tuple(furniture), canvas.grid('task_e'))


TABLE1_TASKS: dict[str, Callable[[], Task]] = {'a': task_a, 'b': task_b, 'c': task_c, 'd': task_d, 'e': task_e}
VARIANTS = ('original', 'no_obstacles', 'scaled_1.5', 'scaled_1.33', 'hand_drawn')


def with_obstacles(grid, obstacles: Sequence[dict]):
    """A copy of the plan with furniture marked on it (the planner knows it), using the simulator's footprints."""
    from intentionnet_bridge.sim.scenario import load_scenario
    from intentionnet_planner.maplite.occupancy import OccupancyMap

    free = grid.free.copy()

    ys, xs = np.mgrid[0:grid.free.shape[0], 0:grid.free.shape[1]]
    centres = np.column_stack([(xs.ravel() + 0.5) * grid.resolution + grid.origin[0],
                               (ys.ravel() + 0.5) * grid.resolution + grid.origin[1]])
    for obstacle in load_scenario({'obstacles': [dict(o) for o in obstacles]}, grid.map_id):
        free[obstacle.contains(centres).reshape(free.shape)] = False
    return OccupancyMap(grid.map_id, grid.resolution, grid.origin, free, np.zeros_like(free), grid.robot_radius)


# ---- Table 2: the 2.5 m corridor --------------------------------------------------------------------------
def corridor(length_m: float) -> Task:
    """A straight 2.5 m wide corridor (the pedestrian and the bins are added by the scenario agents)."""
    canvas = Canvas(length_m + 4, 6.5).room(1, 2, length_m + 3, 4.5)
    return Task('corridor', f'{length_m:.0f} m long, 2.5 m wide corridor', canvas.grid('corridor'),
                ((2, 3.25), (length_m + 2, 3.25)))


# ---- Table 3: the office and the planner's wrong maps -----------------------------------------------------
OFFICE_FURNITURE = (
    {'name': 'cart', 'kind': 'table', 'position': [14.0, 4.4], 'yaw': 0.0},
    {'name': 'boxes', 'kind': 'box', 'position': [25.5, 3.4]},
    {'name': 'bin', 'kind': 'bin', 'position': [31.0, 9.5]},
    {'name': 'chair', 'kind': 'chair', 'position': [31.8, 14.0]},
    {'name': 'shelf', 'kind': 'shelf', 'position': [21.0, 16.3], 'yaw': 0.0},
)


def office() -> Task:
    """A 40 x 20 m office (aspect ratio 2): a corridor loop, offices, an open area; furniture in the corridors."""
    walls = office_walls()
    return Task('office', '40 x 20 m office with furniture', with_obstacles(walls, OFFICE_FURNITURE),
                ((3, 8), (37, 17)), OFFICE_FURNITURE, walls)


def office_walls():
    """The office's walls only (furniture is never on this plan)."""
    canvas = Canvas(40, 20)
    canvas.corridor([(3, 4), (32, 4), (32, 16), (3, 16), (3, 4)], 2.6)
    canvas.corridor([(17, 4), (17, 16)], 2.2)
    canvas.room(34, 2, 39, 18).room(31, 9, 35, 11)                   # open area east, joined by a short hall
    for x0 in (5, 10, 21, 26):
        canvas.room(x0, 6.5, x0 + 4, 13.5).room(x0 + 1.5, 5, x0 + 2.7, 7)  # offices inside the loop
    return canvas.grid('office')


@dataclass(frozen=True)
class MapVariant:
    """A map the planner is given instead of the truth, and how a true point appears on it."""

    name: str
    grid: object
    to_map: Callable[[float, float], tuple[float, float]]
    exact: bool          # the map is metrically right (localisation on it matches the world)


def office_variants(truth: Task) -> dict[str, MapVariant]:
    """Table 3's map modifications of the office."""
    bare = truth.walls
    return {
        'original': MapVariant('original', truth.grid, lambda x, y: (x, y), True),
        'no_obstacles': MapVariant('no_obstacles', bare, lambda x, y: (x, y), True),
        'scaled_1.5': _scaled(bare, 1.5, 'scaled_1.5'),
        'scaled_1.33': _scaled(bare, 4.0 / 3.0, 'scaled_1.33'),
        'hand_drawn': hand_drawn(bare, seed=3),
    }


def _scaled(grid, aspect: float, name: str) -> MapVariant:
    """The plan squeezed lengthwise so that its aspect ratio becomes `aspect` (the height is kept)."""
    import cv2

    from intentionnet_planner.maplite.occupancy import OccupancyMap

    rows, cols = grid.free.shape
    factor = aspect * rows / cols
    new_cols = round(cols * factor)
    free = cv2.resize(grid.free.astype(np.uint8) * 255, (new_cols, rows), interpolation=cv2.INTER_AREA) > 127
    scaled = OccupancyMap('office', grid.resolution, grid.origin, free, np.zeros_like(free), PLANNING_RADIUS_M)
    return MapVariant(name, scaled, lambda x, y: (x * factor, y), False)


def hand_drawn(grid, seed: int) -> MapVariant:
    """A person's sketch of the plan: lengths distorted unevenly, a slight shear, small features dropped."""
    import cv2

    from intentionnet_planner.maplite.occupancy import OccupancyMap

    rng = np.random.default_rng(seed)
    rows, cols = grid.free.shape
    knots_x = np.linspace(0, cols, 6)
    knots_y = np.linspace(0, rows, 4)
    warped_x = np.concatenate([[0], np.cumsum(np.diff(knots_x) * rng.uniform(0.75, 1.3, len(knots_x) - 1))])
    warped_y = np.concatenate([[0], np.cumsum(np.diff(knots_y) * rng.uniform(0.8, 1.25, len(knots_y) - 1))])
    shear = math.tan(math.radians(rng.uniform(2.0, 4.0)))
    out_cols, out_rows = round(warped_x[-1] + shear * rows), round(warped_y[-1])
    v, u = np.mgrid[0:out_rows, 0:out_cols].astype(np.float32)
    src_y = np.interp(v, warped_y, knots_y)
    src_x = np.interp(u - shear * v, warped_x, knots_x)
    free = cv2.remap(grid.free.astype(np.uint8) * 255, src_x.astype(np.float32), src_y.astype(np.float32),
                     cv2.INTER_LINEAR, borderValue=0) > 127
    kernel = cv2.getStructuringElement(cv2.MORPH_RECT, (9, 9))
    free = cv2.morphologyEx(free.astype(np.uint8), cv2.MORPH_OPEN, kernel).astype(bool)  # drop thin details
    sketch = OccupancyMap('office', grid.resolution, grid.origin, free, np.zeros_like(free), PLANNING_RADIUS_M)
    r = grid.resolution

    def to_map(x: float, y: float) -> tuple[float, float]:
        py = float(np.interp(y / r, knots_y, warped_y))
        return (float(np.interp(x / r, knots_x, warped_x)) + shear * py) * r, py * r

    return MapVariant('hand_drawn', sketch, to_map, False)
