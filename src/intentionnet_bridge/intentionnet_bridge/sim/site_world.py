"""A whole site in one MuJoCo world: floor plans placed in UTM (floors stacked), paths over grass, building blocks.

Stairs and linkway Exits that a connection joins are portals (a velocity-driven body cannot climb): reaching
one moves the robot to the other. Outdoors Exits switch the reported layer between a floor plan and `utm`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely
import shapely.affinity

from intentionnet_bridge.sim.appearance import GROUND_STYLES, WALL_STYLES, make_texture
from intentionnet_bridge.sim.collision import CollisionGrid
from intentionnet_bridge.sim.meshes import MeshData, flat_polygon, merge, prism
from intentionnet_bridge.sim.sensors import GpsReference
from intentionnet_bridge.sim.world import Layer, WorldBuilder, WorldError, blocked_cells
from intentionnet_common.geometry import Pose2D

UTM_LAYER = 'utm'
OUTDOOR_RESOLUTION_M = 0.25
OUTDOOR_MARGIN_M = 15.0
WALKWAY_WIDTH_M = 2.5
PORTAL_TYPES = ('stairs', 'linkway')


def _map_rectangle(grid, placement: Pose2D) -> shapely.Polygon:
    """A floor plan's extent as a polygon in UTM."""
    x0, y0 = grid.origin
    corners = [(x0, y0), (x0 + grid.width_m, y0), (x0 + grid.width_m, y0 + grid.height_m), (x0, y0 + grid.height_m)]
    return shapely.Polygon([(p.x, p.y) for p in (placement.compose(Pose2D(x, y, 0.0)) for x, y in corners)])


def _ground_floors(site) -> dict[str, float]:
    """The floor number at ground level per building: the lowest floor with an outdoors Exit (else the lowest)."""
    floors: dict[str, float] = {}
    for local in site.local_maps.values():
        if local.building is None or not isinstance(local.floor, (int, float)):
            continue
        has_door = any(e.map == local.id and e.type == 'outdoors' for e in site.exits.values())
        current = floors.get(local.building)
        if has_door and (current is None or local.floor < current):
            floors[local.building] = float(local.floor)
    for local in site.local_maps.values():
        if local.building is not None and local.building not in floors and isinstance(local.floor, (int, float)):
            floors[local.building] = min(float(m.floor) for m in site.local_maps.values()
                                         if m.building == local.building and isinstance(m.floor, (int, float)))
    return floors


def _height(local, ground: dict[str, float], floor_height: float) -> float:
    """How high above the ground a floor plan's floor lies."""
    if local.building is None or not isinstance(local.floor, (int, float)):
        return 0.0
    return (float(local.floor) - ground[local.building]) * floor_height


def _rasterise(polygons: list[shapely.Polygon], origin: tuple[float, float], shape: tuple[int, int],
               resolution: float) -> np.ndarray:
    """Cells whose centres lie inside any polygon (row 0 at the bottom)."""
    from skimage.draw import polygon as fill

    mask = np.zeros(shape, bool)
    for poly in polygons:
        for part in shapely.get_parts(poly):
            ring = np.asarray(part.exterior.coords)
            rows, cols = fill((ring[:, 1] - origin[1]) / resolution - 0.5, (ring[:, 0] - origin[0]) / resolution - 0.5,
                              shape)
            mask[rows, cols] = True
    return mask


def _stamp_floor_plan(blocked: np.ndarray, origin: tuple[float, float], resolution: float, grid,
                      placement: Pose2D) -> None:
    """Mark the occupied cells of a ground-level floor plan on the outdoor grid (its walls face the outside)."""
    occupied = ~np.asarray(grid.free, bool) & ~np.asarray(grid.unknown, bool)
    x0, y0, x1, y1 = _map_rectangle(grid, placement).bounds
    c0, c1 = max(int((x0 - origin[0]) / resolution), 0), min(int((x1 - origin[0]) / resolution) + 1, blocked.shape[1])
    r0, r1 = max(int((y0 - origin[1]) / resolution), 0), min(int((y1 - origin[1]) / resolution) + 1, blocked.shape[0])
    if c0 >= c1 or r0 >= r1:
        return
    cols, rows = np.meshgrid(np.arange(c0, c1), np.arange(r0, r1))
    east, north = origin[0] + (cols + 0.5) * resolution, origin[1] + (rows + 0.5) * resolution
    c, s = math.cos(placement.yaw), math.sin(placement.yaw)
    dx, dy = east - placement.x, north - placement.y
    local = CollisionGrid(tuple(grid.origin), float(grid.resolution), occupied, outside_blocked=False)
    hits = local.hits(np.column_stack([(c * dx + s * dy).ravel(), (-s * dx + c * dy).ravel()])).reshape(rows.shape)
    blocked[r0:r1, c0:c1] |= hits


def build_site_world(cls, site, scenario, seed: int, config: dict[str, Any]):
    """SimWorld.from_site: see the module docstring."""
    rng = np.random.default_rng(seed)
    gps_layer = site.gps_layer
    placements = {m: site.map_to_utm(m) for m in site.local_maps}
    placed = {m: p for m, p in placements.items() if p is not None}
    rectangles = {m: _map_rectangle(site.local_maps[m].grid, p) for m, p in placed.items()}
    outdoor_parts = list(rectangles.values())
    if gps_layer is not None:
        outdoor_parts += list(gps_layer.buildings) + list(gps_layer.walkways)
    if outdoor_parts:
        x0, y0, x1, y1 = shapely.unary_union(outdoor_parts).bounds
        origin = (round((x0 + x1) / 2, -1), round((y0 + y1) / 2, -1))  # world frame near the site's centre
    else:
        x0 = y0 = x1 = y1 = 0.0
        origin = (0.0, 0.0)
    ground = _ground_floors(site)
    layers: dict[str, Layer] = {}
    side_x = x1 - origin[0] + 50.0  # unplaced floor plans go in a row east of everything
    for map_id, local in site.local_maps.items():
        blocked = blocked_cells(local.grid)
        if blocked.all():
            raise WorldError(f'site {site.name}: map "{map_id}" has no free cells')
        placement = placements[map_id]
        if placement is None:
            to_world = Pose2D(side_x - local.grid.origin[0], -local.grid.origin[1], 0.0)
            side_x += local.grid.width_m + 20.0
        else:
            to_world = Pose2D(placement.x - origin[0], placement.y - origin[1], placement.yaw)
        collision = CollisionGrid(tuple(float(v) for v in local.grid.origin), float(local.grid.resolution), blocked)
        layers[map_id] = Layer(map_id, to_world, _height(local, ground, config['floor_height_m']), collision, True)
    if gps_layer is not None:
        layers[UTM_LAYER] = _outdoor_layer(site, placed, rectangles, (x0, y0, x1, y1), origin, layers)
    world = cls(layers, config, seed)
    builder = WorldBuilder(world, rng)
    for map_id in site.local_maps:
        builder.add_floor_plan(layers[map_id], ceiling=config['ceiling'])
    if gps_layer is not None:
        _add_outdoors(builder, site, rectangles, layers[UTM_LAYER], rng)
        world.gps = _gps_reference(gps_layer, layers[UTM_LAYER], origin)
    world._spec = builder.finish()
    _add_exits(world, site)
    world.finish(scenario, next(iter(site.local_maps), UTM_LAYER))
    return world


def _outdoor_layer(site, placed, rectangles, bounds, origin, layers) -> Layer:
    """The `utm` layer's collision grid: building blocks plus the walls of ground-level floor plans."""
    x0, y0, x1, y1 = bounds
    grid_origin = (x0 - OUTDOOR_MARGIN_M, y0 - OUTDOOR_MARGIN_M)
    shape = (int(math.ceil((y1 - y0 + 2 * OUTDOOR_MARGIN_M) / OUTDOOR_RESOLUTION_M)),
             int(math.ceil((x1 - x0 + 2 * OUTDOOR_MARGIN_M) / OUTDOOR_RESOLUTION_M)))
    blocks = _building_blocks(site, rectangles)
    blocked = _rasterise(blocks, grid_origin, shape, OUTDOOR_RESOLUTION_M)
    for map_id, placement in placed.items():
        if layers[map_id].z == 0.0:
            _stamp_floor_plan(blocked, grid_origin, OUTDOOR_RESOLUTION_M, site.local_maps[map_id].grid, placement)
    return Layer(UTM_LAYER, Pose2D(-origin[0], -origin[1], 0.0), 0.0,
                 CollisionGrid(grid_origin, OUTDOOR_RESOLUTION_M, blocked), indoor=False)


def _building_blocks(site, rectangles) -> list[shapely.Polygon]:
    """OSM building footprints that no placed floor plan stands in (those draw their own walls)."""
    plans = shapely.unary_union(list(rectangles.values())) if rectangles else None
    blocks = []
    for building in site.gps_layer.buildings:
        if plans is not None and building.intersection(plans).area > 0.2 * building.area:
            continue
        blocks.append(building)
    return blocks


def _add_outdoors(builder: WorldBuilder, site, rectangles, layer: Layer, rng: np.random.Generator) -> None:
    """Grass, paved walkways and building blocks, meshed in world coordinates (UTM is too large for float32)."""
    grid = layer.collision
    width, height = grid.blocked.shape[1] * grid.resolution, grid.blocked.shape[0] * grid.resolution
    grass = builder.material(make_texture(rng, GROUND_STYLES, 'ground', 'grass'), uniform=True)
    centre = (grid.origin[0] + width / 2, grid.origin[1] + height / 2)
    builder.add_slab(centre, (width, height), -0.03, grass, layer.to_world)
    identity = Pose2D(0.0, 0.0, 0.0)

    def to_world(geometry):
        return shapely.affinity.translate(geometry, layer.to_world.x, layer.to_world.y)

    walkways = shapely.unary_union([to_world(w).buffer(WALKWAY_WIDTH_M / 2) for w in site.gps_layer.walkways])
    paving = make_texture(rng, GROUND_STYLES, 'walkway', 'paving')
    builder.add_mesh(flat_polygon(walkways, 0.005, paving.metres), builder.material(paving, uniform=False),
                     identity, 0.0)
    styles = sorted(WALL_STYLES)
    by_style: dict[str, list[MeshData]] = {}
    for building in _building_blocks(site, rectangles):
        style = styles[int(rng.integers(len(styles)))]
        for part in shapely.get_parts(to_world(building).buffer(0)):
            by_style.setdefault(style, []).append(prism(part, float(rng.uniform(6.0, 18.0)), 0.0, 2.0))
    for style, meshes in by_style.items():
        texture = make_texture(rng, WALL_STYLES, f'building_{style}', style)
        builder.add_mesh(merge(meshes), builder.material(texture, uniform=False), identity, 0.0)
    builder.add_sky(rng)


def _gps_reference(gps_layer, layer: Layer, origin: tuple[float, float]) -> GpsReference:
    """World metres -> lat/lon through the site's UTM zone; distance to buildings from the outdoor grid."""
    from scipy.ndimage import distance_transform_edt

    grid = layer.collision
    distance = distance_transform_edt(~grid.blocked) * grid.resolution

    def building_distance(x: float, y: float) -> float:
        rows, cols, inside = grid.cells(np.array([[x + origin[0], y + origin[1]]]))
        return float(distance[rows[0], cols[0]]) if inside[0] else math.inf

    return GpsReference(lambda x, y: gps_layer.to_latlon(x + origin[0], y + origin[1]), building_distance)


def _add_exits(world, site) -> None:
    """Portals for connected stairs/linkway Exits; layer switches at outdoors Exits of placed maps."""
    for a, b in site.connections:
        exit_a, exit_b = site.exits[a], site.exits[b]
        if exit_a.type in PORTAL_TYPES and exit_b.type in PORTAL_TYPES:
            world.portals[a] = (exit_a.map, *exit_a.position, b)
            world.portals[b] = (exit_b.map, *exit_b.position, a)
    if UTM_LAYER not in world.layers:
        return
    for exit_id, exit_ in site.exits.items():
        if exit_.type == 'outdoors' and site.map_to_utm(exit_.map) is not None:
            world.layer_exits.append((exit_id, exit_.map, *exit_.position))
            world.exit_outward[exit_id] = _outward_heading(site.local_maps[exit_.map].grid, *exit_.position)


def _outward_heading(grid, x: float, y: float) -> float:
    """The heading out of a floor plan through a door at (x, y): towards the map edge nearest to it."""
    x0, y0 = float(grid.origin[0]), float(grid.origin[1])
    gaps = {math.pi: x - x0, 0.0: x0 + grid.width_m - x, -math.pi / 2: y - y0, math.pi / 2: y0 + grid.height_m - y}
    return min(gaps, key=gaps.get)
