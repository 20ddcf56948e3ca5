"""Procedural training worlds and the fixed held-out set, as occupancy grids the simulator extrudes.

A world is a lattice of corridor junctions (3- and 4-way where extra edges join the spanning
tree) with features drawn per kind: rooms behind doors, open halls with pillars, outdoor
footpaths at free angles with plazas, stairs landings (dead-end alcoves), furniture, and people walking up
and down corridors. Parks are open ground: paved paths over grass with buildings between them and no walls
to stop a robot that leaves the path. Training seeds and held-out seeds never overlap, so no held-out world
is ever trained on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import cv2
import numpy as np

WALLED_KINDS = ('corridors', 'offices', 'halls', 'footpaths', 'mixed')
KINDS = (*WALLED_KINDS, 'parks')
VALIDATION_SEED_BASE = 900_000     # `validation`: choosing between checkpoints; training seeds stay below it
HELDOUT_SEED_BASE = 1_000_000
# Two of each walled kind, seeds whose worlds are large enough for 100-300 m routes with 3+ turns.
VALIDATION_PROCEDURAL = (('corridors', 900005), ('offices', 900001), ('halls', 900007), ('footpaths', 900008),
                         ('mixed', 900004), ('corridors', 900010), ('offices', 900006), ('halls', 900012),
                         ('footpaths', 900013), ('mixed', 900014))
HELDOUT_PROCEDURAL = tuple((kind, HELDOUT_SEED_BASE + i) for i, kind in enumerate(WALLED_KINDS * 2))
HELDOUT_PARKS = tuple(('parks', HELDOUT_SEED_BASE + 10 + i) for i in range(3))   # `heldout-parks`, evaluated apart
HELDOUT_FLOORPLANS = (
    'willow_navigation_stage/willow-full-0.05.yaml',
    'ipa_test_maps/office_a.yaml',
    'ipa_test_maps/lab_ipa.yaml',
)
# Other maps of the held-out buildings: never trained on either.
HELDOUT_BUILDING_MAPS = ('willow_navigation_stage/willow-full.yaml', 'turtlebot_willow/willow-2010-02-18-0.10.yaml')
# Real floor plans of two more buildings, for `validation` (intel_map is the same Intel lab: never trained on).
VALIDATION_FLOORPLANS = ('nus_intention_net/AS6_L5.yaml', 'ipa_test_maps/lab_intel.yaml')
VALIDATION_BUILDING_MAPS = ('ipa_test_maps/intel_map.yaml',)
# Real floor plans of other buildings that `floorplans[:N]` trains on (freiburg_building79 is left out: it has no
# 30-90 m route with a turn).
TRAINING_FLOORPLANS = (
    'nus_intention_net/COM1_L1.yaml',
    'ipa_test_maps/NLB.yaml',
    'ipa_test_maps/office_e.yaml',
    'ipa_test_maps/Freiburg52_scan.yaml',
    'ipa_test_maps/Freiburg79_scan.yaml',
    'ipa_test_maps/Freiburg101_scan.yaml',
    'f1tenth_levine/levine.yaml',
)
RESOLUTION_M = 0.1
FURNITURE_KINDS = ('box', 'bin', 'chair', 'shelf')
OBSTACLE_FOOTPRINTS = {'box': (0.6, 0.6), 'bin': (0.5, 0.5), 'chair': (0.5, 0.5), 'shelf': (1.2, 0.4),
                       'table': (1.4, 0.8), 'pedestrian': (0.5, 0.5)}   # the simulator's default sizes


class WorldError(ValueError):
    """A world specification cannot be turned into worlds; the message says which part and why."""


@dataclass(frozen=True)
class WorldSource:
    """Where a world comes from: a procedural kind and seed, or a map_server YAML floor plan."""

    kind: str
    seed: int = 0
    map_yaml: Path | None = None

    @property
    def name(self) -> str:
        """A stable, human-readable id used in bag names and reports."""
        if self.map_yaml is not None:
            return f'floorplan-{self.map_yaml.stem}'
        return f'{self.kind}-{self.seed}'

    @property
    def heldout(self) -> bool:
        """Held-out worlds are evaluation only: seeds at or above HELDOUT_SEED_BASE and the maps of the held-out
        buildings (a floor plan from elsewhere is a training world)."""
        if self.map_yaml is None:
            return self.seed >= HELDOUT_SEED_BASE
        return self.map_yaml.resolve() in _map_paths(HELDOUT_FLOORPLANS, HELDOUT_BUILDING_MAPS)

    @property
    def evaluation_only(self) -> bool:
        """Never driven for training data: the held-out set and the validation set that checkpoints are chosen on."""
        if self.heldout:
            return True
        if self.map_yaml is None:
            return self.seed >= VALIDATION_SEED_BASE
        return self.map_yaml.resolve() in _map_paths(VALIDATION_FLOORPLANS, VALIDATION_BUILDING_MAPS)


@dataclass
class Layout:
    """A drawn world before it becomes an OccupancyMap: free cells with row 0 at the bottom."""

    free: np.ndarray
    resolution: float = RESOLUTION_M
    origin: tuple[float, float] = (0.0, 0.0)
    junctions: list[tuple[float, float]] = field(default_factory=list)
    obstacles: list[dict] = field(default_factory=list)   # scenario entries: furniture the simulator draws
    pedestrians: list[dict] = field(default_factory=list)  # scenario entries: people walking a path
    walkways: np.ndarray | None = None   # open ground: the paved cells (routes keep to them); None: walled world


@dataclass(frozen=True)
class _Style:
    """How a kind of world is drawn (probabilities and sizes in metres)."""

    spacing: tuple[float, float]
    width: tuple[float, float]
    jitter: float
    extra_edges: float
    room_p: float
    hall_p: float
    plaza_p: float
    landing_p: float
    boxes_per_100m: float
    pedestrian_p: float        # share of corridors with someone walking up and down them


_STYLES = {
    'corridors': _Style((9, 14), (2.0, 3.0), 0.0, 0.35, 0.0, 0.0, 0.0, 0.25, 2.0, 0.15),
    'offices': _Style((10, 14), (2.0, 2.6), 0.0, 0.25, 0.6, 0.0, 0.0, 0.1, 2.0, 0.15),
    'halls': _Style((11, 15), (2.4, 3.0), 0.0, 0.3, 0.1, 0.4, 0.0, 0.1, 3.0, 0.25),
    'footpaths': _Style((10, 16), (2.0, 2.8), 3.0, 0.3, 0.0, 0.0, 0.35, 0.0, 2.0, 0.3),
    'mixed': _Style((9, 15), (2.0, 3.0), 1.5, 0.3, 0.3, 0.2, 0.15, 0.15, 2.5, 0.2),
    'parks': _Style((12, 18), (2.0, 3.0), 3.0, 0.3, 0.0, 0.0, 0.3, 0.0, 1.5, 0.3),
}
BUILDING_GAP_M = 2.0           # parks: buildings keep this far from any path
PEDESTRIAN_SPEED_MPS = (0.5, 1.1)
PEDESTRIAN_WALL_GAP_M = 0.1    # people keep to one side of a corridor, this close to the wall


def parse_world_spec(spec: str) -> list[WorldSource]:
    """`KIND:N[@SEED]`, `train:N[@SEED]` (kinds in turn), `floorplans[:N]`, `validation[:N]`, `heldout[:N]`, or a
    map YAML path, comma-separated."""
    sources: list[WorldSource] = []
    for item in (part.strip() for part in spec.split(',')):
        if not item:
            continue
        if item.partition(':')[0] in _NAMED_SETS:
            sources.extend(_named_set_item(item))
        elif item.endswith(('.yaml', '.yml')):
            path = Path(item)
            if not path.is_file():
                raise WorldError(f'world spec "{item}": map YAML not found')
            sources.append(WorldSource('floorplan', 0, path.resolve()))
        else:
            sources.extend(_procedural_item(item))
    if not sources:
        raise WorldError(f'world spec "{spec}" names no worlds (try "train:20" or "heldout")')
    return sources


def _map_paths(*groups: tuple[str, ...]) -> set[Path]:
    """Resolved paths of the maps named (relative to the occupancy root)."""
    root = default_occupancy_root()
    return {(root / rel).resolve() for group in groups for rel in group}


def _named_set_item(item: str) -> list[WorldSource]:
    """`NAME` (a whole fixed set: heldout, heldout-parks, validation, floorplans) or `NAME:N` (its first N worlds)."""
    name, _, count = item.partition(':')
    if count and not (count.isdigit() and int(count) >= 1):
        raise WorldError(f'world spec item "{item}": expected {name}[:N] with N >= 1')
    worlds = _NAMED_SETS[name]()
    return worlds[:int(count)] if count else worlds


def _procedural_item(item: str) -> list[WorldSource]:
    """Parse `KIND:N[@SEED]`; training items may not reach into the validation and held-out seed ranges."""
    kind, _, rest = item.partition(':')
    count_text, _, seed_text = rest.partition('@')
    if kind not in (*KINDS, 'train'):
        raise WorldError(f'world spec item "{item}": unknown kind "{kind}" '
                         f'(known: train, floorplans, validation, heldout, {", ".join(KINDS)})')
    try:
        count = int(count_text or 1)
        seed = int(seed_text or 0)
    except ValueError as exc:
        raise WorldError(f'world spec item "{item}": expected KIND:COUNT[@SEED] with integers') from exc
    if count < 1 or seed < 0 or seed + count > VALIDATION_SEED_BASE:
        raise WorldError(f'world spec item "{item}": count must be >= 1 and seeds in [0, {VALIDATION_SEED_BASE})')
    kinds = KINDS if kind == 'train' else (kind,)
    return [WorldSource(kinds[(seed + i) % len(kinds)], seed + i) for i in range(count)]


def heldout_worlds(data_root: Path | None = None) -> list[WorldSource]:
    """The fixed evaluation set: ten procedural worlds of every kind and three real floor plans."""
    return _fixed_set(HELDOUT_PROCEDURAL, HELDOUT_FLOORPLANS, data_root)


def training_floorplans() -> list[WorldSource]:
    """The real floor plans `floorplans` trains on; all of them must be there (a missing map is an error)."""
    root = default_occupancy_root()
    missing = [rel for rel in TRAINING_FLOORPLANS if not (root / rel).is_file()]
    if missing:
        raise WorldError(f'world spec "floorplans": training floor plans missing under {root}: {", ".join(missing)}')
    return _fixed_set((), TRAINING_FLOORPLANS)


def _fixed_set(procedural: tuple[tuple[str, int], ...], floorplans: tuple[str, ...],
               data_root: Path | None = None) -> list[WorldSource]:
    """Procedural (kind, seed) worlds, then the floor plans (relative to the occupancy root) that are there."""
    root = data_root or default_occupancy_root()
    plans = [WorldSource('floorplan', 0, root / rel) for rel in floorplans if (root / rel).is_file()]
    return [WorldSource(kind, seed) for kind, seed in procedural] + plans


def validation_worlds(data_root: Path | None = None) -> list[WorldSource]:
    """Where checkpoints are compared (never trained on, and not the held-out set they are reported on): ten
    procedural worlds and two real floor plans."""
    return _fixed_set(VALIDATION_PROCEDURAL, VALIDATION_FLOORPLANS, data_root)


# The fixed sets a world spec names (`NAME[:N]`).
_NAMED_SETS = {'heldout': heldout_worlds, 'heldout-parks': lambda: [WorldSource(k, s) for k, s in HELDOUT_PARKS],
               'validation': validation_worlds, 'floorplans': training_floorplans}


def default_occupancy_root() -> Path:
    """../shared/data/occupancy beside the repository (never copied into it)."""
    return Path(__file__).resolve().parents[4].parent / 'shared' / 'data' / 'occupancy'


def draw_world(kind: str, seed: int) -> Layout:
    """Draw one procedural world; the same kind and seed always give the same grid."""
    if kind not in _STYLES:
        raise WorldError(f'unknown world kind "{kind}" (known: {", ".join(KINDS)})')
    style = _STYLES[kind]
    rng = np.random.default_rng(seed)
    if kind == 'parks':
        return _draw_park(style, rng, seed)
    nodes, corridors, free = _network(style, rng)
    edges = [edge for edge, _ in corridors]
    degree = _degrees(nodes, edges)
    for index, point in enumerate(nodes):
        _decorate_node(free, point, degree[index], style, rng)
    _add_rooms(free, nodes, edges, style, rng)
    _close_border(free)
    walls = free.astype(bool)
    obstacles = _place_furniture(free, style, rng)
    # Their own random stream: adding people leaves every layout and its furniture as it was.
    pedestrians = _place_pedestrians(free, nodes, corridors, style, np.random.default_rng([seed, 1]))
    return Layout(walls, RESOLUTION_M, (0.0, 0.0), _junctions(nodes, degree), obstacles, pedestrians)


def _network(style: _Style, rng: np.random.Generator) -> tuple[np.ndarray, list[tuple[tuple[int, int], float]],
                                                                 np.ndarray]:
    """Junctions, corridors (edge, width) and the grid with the corridors carved free."""
    nodes, edges = _lattice(style, rng)
    extent = nodes.max(axis=0) + 8.0
    free = np.zeros((int(math.ceil(extent[1] / RESOLUTION_M)), int(math.ceil(extent[0] / RESOLUTION_M))), np.uint8)
    widths = [float(rng.uniform(*style.width)) for _ in edges]
    for (a, b), width in zip(edges, widths, strict=True):
        _carve_segment(free, nodes[a], nodes[b], width)
    return nodes, list(zip(edges, widths, strict=True)), free


def _close_border(grid: np.ndarray) -> None:
    """Block the outermost cells, in place: every world is closed."""
    grid[[0, -1], :] = 0
    grid[:, [0, -1]] = 0


def _degrees(nodes: np.ndarray, edges: list[tuple[int, int]]) -> np.ndarray:
    """How many corridors meet at each node."""
    return np.bincount(np.array(edges).ravel(), minlength=len(nodes))


def _junctions(nodes: np.ndarray, degree: np.ndarray) -> list[tuple[float, float]]:
    """Nodes where three or more corridors meet."""
    return [tuple(map(float, nodes[i])) for i in range(len(nodes)) if degree[i] >= 3]


def _draw_park(style: _Style, rng: np.random.Generator, seed: int) -> Layout:
    """Paths over open grass with plazas at some junctions, buildings in the blocks between (kept off the paths)."""
    nodes, corridors, paths = _network(style, rng)
    for point in nodes:
        if rng.random() < style.plaza_p:
            cv2.circle(paths, _cell(point), int(rng.uniform(2.5, 4.5) / RESOLUTION_M), 1, thickness=-1)
    _close_border(paths)
    ground = np.ones_like(paths)
    _close_border(ground)   # a fence round the park
    from_path = cv2.distanceTransform(1 - paths, cv2.DIST_L2, 5) * RESOLUTION_M
    room = np.argwhere(from_path > BUILDING_GAP_M + 2.0)   # where a building at least 2.8 m across fits
    for _ in range(min(int(rng.integers(3, 9)), len(room))):
        row, col = room[rng.integers(len(room))]
        reach = min((from_path[row, col] - BUILDING_GAP_M) / math.sqrt(2), 8.0)
        _carve_rect(ground, np.array([col, row]) * RESOLUTION_M, rng.uniform(0.6, 1.0, size=2) * reach, 0)
    walkways = paths.astype(bool)
    obstacles = _place_furniture(paths, style, rng)   # benches and bins at the path edges
    pedestrians = _place_pedestrians(paths, nodes, corridors, style, np.random.default_rng([seed, 1]))
    degree = _degrees(nodes, [edge for edge, _ in corridors])
    return Layout(ground.astype(bool), RESOLUTION_M, (0.0, 0.0), _junctions(nodes, degree), obstacles, pedestrians,
                  walkways)


def _lattice(style: _Style, rng: np.random.Generator) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Junction positions on a jittered lattice and edges: a random spanning tree plus extra loops."""
    cols, rows = int(rng.integers(3, 6)), int(rng.integers(3, 6))
    spacing = rng.uniform(*style.spacing, size=2)
    grid = np.stack(np.meshgrid(np.arange(cols), np.arange(rows), indexing='xy'), -1).reshape(-1, 2)
    nodes = 5.0 + grid * spacing + rng.uniform(-style.jitter, style.jitter, grid.shape)
    neighbours = [(i, j) for i in range(len(grid)) for j in range(i + 1, len(grid))
                  if np.abs(grid[i] - grid[j]).sum() == 1]
    order = rng.permutation(len(neighbours))
    parent = list(range(len(grid)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    edges = []
    for k in order:
        a, b = neighbours[k]
        if root(a) != root(b):
            parent[root(a)] = root(b)
            edges.append((a, b))
        elif rng.random() < style.extra_edges:
            edges.append((a, b))
    return np.maximum(nodes, 5.0), edges


def _cell(point: np.ndarray) -> tuple[int, int]:
    """OpenCV (col, row) of a point in metres (row 0 at the bottom, as the OccupancyMap has it)."""
    return int(round(point[0] / RESOLUTION_M)), int(round(point[1] / RESOLUTION_M))


def _carve_segment(free: np.ndarray, a: np.ndarray, b: np.ndarray, width: float) -> None:
    """A corridor or footpath of the given width between two junctions."""
    cv2.line(free, _cell(a), _cell(b), 1, thickness=max(1, int(round(width / RESOLUTION_M))), lineType=cv2.LINE_8)


def _carve_rect(free: np.ndarray, centre: np.ndarray, half: np.ndarray, value: int = 1) -> None:
    """An axis-aligned rectangle of free (or occupied) space."""
    cv2.rectangle(free, _cell(centre - half), _cell(centre + half), value, thickness=-1)


def _decorate_node(free: np.ndarray, point: np.ndarray, degree: int, style: _Style, rng: np.random.Generator) -> None:
    """Open halls with pillars, outdoor plazas, or a stairs landing at a junction."""
    draw = rng.random()
    if draw < style.hall_p:
        half = rng.uniform(3.5, 5.5, size=2)
        _carve_rect(free, point, half)
        for pillar in _pillar_grid(point, half, rng):
            _carve_rect(free, pillar, np.array([0.25, 0.25]), 0)
    elif draw < style.hall_p + style.plaza_p:
        cv2.circle(free, _cell(point), int(rng.uniform(2.5, 4.5) / RESOLUTION_M), 1, thickness=-1)
    elif degree <= 2 and draw < style.hall_p + style.plaza_p + style.landing_p:
        direction = rng.choice([-1.0, 1.0]) * np.array([1.0, 0.0] if rng.random() < 0.5 else [0.0, 1.0])
        _carve_rect(free, point + direction * 2.2, np.array([1.6, 1.6]))


def _pillar_grid(centre: np.ndarray, half: np.ndarray, rng: np.random.Generator) -> list[np.ndarray]:
    """Pillars in a hall, spaced so a Spot passes between any two."""
    pitch = rng.uniform(3.0, 4.0)
    xs = np.arange(-half[0] + pitch, half[0] - 1.0, pitch)
    ys = np.arange(-half[1] + pitch, half[1] - 1.0, pitch)
    return [centre + np.array([x, y]) for x in xs for y in ys if abs(x) > 1.6 or abs(y) > 1.6]


def _pick_corridor_side(nodes: np.ndarray, a: int, b: int, p: float, min_length_m: float,
                        rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, float] | None:
    """With probability p, a corridor at least min_length_m long: its direction, a random side's normal, its length."""
    if rng.random() >= p:
        return None
    along = nodes[b] - nodes[a]
    length = float(np.linalg.norm(along))
    if length < min_length_m:
        return None
    unit = along / length
    return unit, np.array([-unit[1], unit[0]]) * rng.choice([-1.0, 1.0]), length


def _add_rooms(free: np.ndarray, nodes: np.ndarray, edges: list[tuple[int, int]], style: _Style,
               rng: np.random.Generator) -> None:
    """Rooms beside corridors, each reached through one door about a metre wide."""
    for a, b in edges:
        picked = _pick_corridor_side(nodes, a, b, style.room_p, 8.0, rng)
        if picked is None:
            continue
        unit, normal, length = picked
        mid = nodes[a] + unit * length * rng.uniform(0.4, 0.6)
        depth, span = rng.uniform(3.0, 4.5), min(rng.uniform(3.5, 5.5), length - 4.0)
        wall = 1.5 + 0.3
        room_centre = mid + normal * (wall + depth / 2)
        corners = [room_centre + su * unit * span / 2 + sn * normal * depth / 2 for su in (-1, 1) for sn in (-1, 1)]
        box = np.array(corners)
        if box.min() < 1.0 or box[:, 0].max() >= free.shape[1] * RESOLUTION_M - 1 or \
                box[:, 1].max() >= free.shape[0] * RESOLUTION_M - 1:
            continue
        polygon = np.array([_cell(c) for c in box[[0, 1, 3, 2]]], np.int32)
        cv2.fillPoly(free, [polygon], 1)
        door_width = rng.uniform(1.1, 1.4)
        _carve_segment(free, mid, mid + normal * (wall + 0.3), door_width)


def _place_furniture(free: np.ndarray, style: _Style, rng: np.random.Generator) -> list[dict]:
    """Boxes, bins, chairs and shelves against walls, kept only where the world stays passable for a Spot."""
    clearance = cv2.distanceTransform(free, cv2.DIST_L2, 5) * RESOLUTION_M
    free_length_m = free.sum() * RESOLUTION_M ** 2 / 2.5
    wanted = rng.poisson(style.boxes_per_100m * free_length_m / 100.0)
    candidates = np.argwhere((clearance > 0.35) & (clearance < 0.6))
    pieces = _passable_pieces(free)
    placed: list[dict] = []
    for _ in range(min(wanted, len(candidates))):
        row, col = candidates[rng.integers(len(candidates))]
        kind = str(rng.choice(FURNITURE_KINDS))
        item = {'kind': kind, 'position': [round(col * RESOLUTION_M, 2), round(row * RESOLUTION_M, 2)],
                'yaw': round(float(rng.uniform(-math.pi, math.pi)), 3),
                'colour': [round(float(c), 2) for c in rng.uniform(0.15, 0.9, 3)]}
        trial = free.copy()
        rasterise_obstacles(trial, [item])
        if _passable_pieces(trial) == pieces:
            free[:] = trial
            placed.append({**item, 'name': f'{kind}_{len(placed)}'})
    return placed


def _place_pedestrians(free: np.ndarray, nodes: np.ndarray, corridors: list[tuple[tuple[int, int], float]],
                       style: _Style, rng: np.random.Generator) -> list[dict]:
    """People walking up and down corridors on one side, so a Spot can pass them on the other."""
    radius = OBSTACLE_FOOTPRINTS['pedestrian'][1] / 2
    clearance = cv2.distanceTransform(free, cv2.DIST_L2, 5) * RESOLUTION_M
    walkers: list[dict] = []
    for (a, b), width in corridors:
        picked = _pick_corridor_side(nodes, a, b, style.pedestrian_p, 6.0, rng)
        if picked is None:
            continue
        unit, normal, length = picked
        side = normal * (width / 2 - radius - PEDESTRIAN_WALL_GAP_M)
        start, end = nodes[a] + unit * 2.0 + side, nodes[b] - unit * 2.0 + side
        lane = start + (end - start) * np.linspace(0.0, 1.0, int(length / 0.25))[:, None]
        cols, rows = np.round(lane / RESOLUTION_M).astype(int).T
        inside = (rows >= 0) & (rows < free.shape[0]) & (cols >= 0) & (cols < free.shape[1])
        if not inside.all() or (clearance[rows, cols] < radius + 0.1).any():   # furniture or a narrow stretch
            continue
        walkers.append({'name': f'pedestrian_{len(walkers)}',
                        'path': [[round(float(v), 2) for v in start], [round(float(v), 2) for v in end]],
                        'speed': round(float(rng.uniform(*PEDESTRIAN_SPEED_MPS)), 2),
                        'colour': [round(float(c), 2) for c in rng.uniform(0.1, 0.8, 3)]})
    return walkers


def rasterise_obstacles(free: np.ndarray, obstacles: list[dict], resolution: float = RESOLUTION_M,
                        origin: tuple[float, float] = (0.0, 0.0)) -> None:
    """Mark scenario obstacles' footprints (with a 5 cm margin) as blocked cells, in place."""
    for item in obstacles:
        length, width = OBSTACLE_FOOTPRINTS[item['kind']]
        centre = ((item['position'][0] - origin[0]) / resolution, (item['position'][1] - origin[1]) / resolution)
        size = ((length + 0.1) / resolution, (width + 0.1) / resolution)
        corners = cv2.boxPoints((centre, size, math.degrees(item.get('yaw', 0.0))))
        cv2.fillPoly(free, [np.round(corners).astype(np.int32)], 0)


def _passable_pieces(free: np.ndarray) -> int:
    """How many separate regions a Spot (0.6 m clearance) can drive in."""
    clearance = cv2.distanceTransform(free, cv2.DIST_L2, 5) * RESOLUTION_M
    count, _ = cv2.connectedComponents((clearance > 0.6).astype(np.uint8))
    return count


@dataclass
class World:
    """A world ready to simulate: walls for the simulator, furniture and people as a scenario, and the grid the expert
    plans on (furniture blocked; people move, so the expert watches them instead)."""

    source: WorldSource
    grid: object            # OccupancyMap of the walls (what SimWorld.from_grid extrudes)
    planning_grid: object   # the same with the furniture's footprints blocked
    scenario: dict
    walkways: np.ndarray | None = None   # open ground: the paved cells of `grid` (the simulator draws paths on grass)

    @property
    def name(self) -> str:
        """The world's id (also its simulator layer name)."""
        return self.source.name

    @cached_property
    def wall_field(self):
        """The walls of `grid` as the distance field the scan matcher lays scans on (built on first use)."""
        from intentionnet_localiser.scan_matcher import WallDistanceField

        return WallDistanceField(self.grid)


def load_world(source: WorldSource, robot_radius: float = 0.35) -> World:
    """Build a world source: procedural grids drawn on the fly, floor plans loaded from their YAML."""
    from intentionnet_planner.maplite import OccupancyMap, load_map_yaml

    if source.map_yaml is not None:
        grid = load_map_yaml(source.map_yaml, robot_radius=robot_radius, map_id=source.name)
        return World(source, grid, grid, {})
    layout = draw_world(source.kind, source.seed)
    unknown = np.zeros_like(layout.free)
    grid = OccupancyMap(map_id=source.name, resolution=layout.resolution, origin=layout.origin,
                        free=layout.free, unknown=unknown, robot_radius=robot_radius)
    drivable = (layout.free if layout.walkways is None else layout.walkways).astype(np.uint8)
    rasterise_obstacles(drivable, layout.obstacles, layout.resolution, layout.origin)
    planning = OccupancyMap(map_id=source.name, resolution=layout.resolution, origin=layout.origin,
                            free=drivable.astype(bool), unknown=unknown, robot_radius=robot_radius)
    # Held-out worlds keep their fixed furniture-only scenes, so results stay comparable between releases;
    # the scenario suite (Table 2) tests people in the way.
    people = [] if source.evaluation_only else layout.pedestrians
    return World(source, grid, planning, {'obstacles': layout.obstacles, 'pedestrians': people}, layout.walkways)

