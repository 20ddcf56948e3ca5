"""The MuJoCo world: floor plans extruded into textured walls, floors, ceilings, obstacles and the robot's cameras."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from intentionnet_bridge.sim.appearance import (
    FLOOR_STYLES,
    GROUND_STYLES,
    WALL_STYLES,
    Lighting,
    Texture,
    make_lighting,
    make_texture,
)
from intentionnet_bridge.sim.collision import CollisionGrid, transform_points
from intentionnet_bridge.sim.meshes import MeshData, extrude_segments, flat_polygon, mask_polygons, wall_segments
from intentionnet_bridge.sim.scenario import Obstacle, load_scenario
from intentionnet_bridge.sim.sensors import GpsReference
from intentionnet_common.config import merge_config
from intentionnet_common.geometry import Pose2D

ROBOT_GROUP = 3  # geom group of the robot's own body, hidden from its cameras
WORLD_DEFAULTS: dict[str, Any] = {
    'wall_height_m': 2.6,
    'floor_height_m': 4.0,       # vertical spacing of stacked floors of one building
    'region_m': 15.0,            # appearance changes between square regions of this size
    'wall_tolerance_m': 0.1,     # drawn walls may deviate this much from the grid (collisions use the grid)
    'ceiling': True,
    'cameras': {
        'height_m': 0.6, 'forward_m': 0.45, 'yaw_deg': 37.5, 'hfov_deg': 65.0, 'pitch_deg': 0.0},
    'robot': {'length_m': 1.1, 'width_m': 0.5},
}
CAMERA_NAMES = ('left', 'center', 'right')


class WorldError(ValueError):
    """A map or site cannot be built into a world; the message says which and why."""


@dataclass
class Layer:
    """One map-lite layer placed in the world: a floor plan (or the outdoor UTM layer)."""

    id: str
    to_world: Pose2D          # where the layer frame lies in the world frame
    z: float                  # height of its floor in the world
    collision: CollisionGrid  # blocked cells in the layer frame
    indoor: bool

    def to_world_pose(self, pose: Pose2D) -> Pose2D:
        """A pose in this layer's frame, in the world frame."""
        return self.to_world.compose(pose)

    def from_world_pose(self, pose: Pose2D) -> Pose2D:
        """A world-frame pose in this layer's frame."""
        return self.to_world.between(pose)


def blocked_cells(grid) -> np.ndarray:
    """Cells a robot cannot stand on: occupied or unknown."""
    return ~(np.asarray(grid.free, bool) & ~np.asarray(grid.unknown, bool))


@dataclass
class SimWorld:
    """Layers, obstacles and a compiled MuJoCo model; rebuilt (recompiled) when obstacles are added."""

    layers: dict[str, Layer]
    config: dict[str, Any]
    seed: int
    obstacles: dict[str, Obstacle] = field(default_factory=dict)
    portals: dict[str, tuple[str, float, float, str]] = field(default_factory=dict)  # exit -> layer, x, y, partner
    layer_exits: list[tuple[str, str, float, float]] = field(default_factory=list)   # outdoors exits: id, map, x, y
    exit_outward: dict[str, float] = field(default_factory=dict)  # outdoors exit -> heading out of its map (map frame)
    gps: Any = None           # GpsReference, or None where the world has no GPS
    version: int = 0          # bumped on every recompile, so renderers know to rebuild
    cull_bounds: dict[str, tuple[float, float, float]] = field(default_factory=dict)  # cullable geom: x, y, radius
    cull_ids: np.ndarray = field(default_factory=lambda: np.zeros(0, int), repr=False)
    cull_circles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)), repr=False)
    _spec: mujoco.MjSpec | None = field(default=None, repr=False)
    model: mujoco.MjModel | None = field(default=None, repr=False)
    data: mujoco.MjData | None = field(default=None, repr=False)

    # -- construction ----------------------------------------------------------------------------
    @classmethod
    def from_grid(cls, grid, seed: int = 0, scenario=None, config: dict[str, Any] | None = None,
                  gps: GpsReference | tuple[float, float] | None = None, indoor: bool = True,
                  walkways: np.ndarray | None = None) -> SimWorld:
        """A one-layer world from an OccupancyMap (the layer is named after grid.map_id); fast enough per episode.

        `gps`: a GpsReference, or the (lat, lon) of the grid's origin for a flat local frame whose walls cause
        multipath; without it the world has no GPS. `indoor` worlds never get a fix. `walkways`: a mask of the
        grid's cells that are paved: the world is then open ground (grass, paths, sky) with walls only where
        the grid is blocked (buildings).
        """
        config = merge_config(WORLD_DEFAULTS, config or {}, 'world config')
        blocked = blocked_cells(grid)
        if blocked.ndim != 2 or blocked.all():
            raise WorldError(f'map "{grid.map_id}": no free cells, nothing to drive on')
        collision = CollisionGrid(tuple(float(v) for v in grid.origin), float(grid.resolution), blocked)
        layer = Layer(grid.map_id, Pose2D(0.0, 0.0, 0.0), 0.0, collision, indoor=indoor)
        if isinstance(gps, tuple):
            gps = GpsReference.flat(gps[0], gps[1], wall_distance(collision))
        world = cls({layer.id: layer}, config, seed, gps=gps)
        builder = WorldBuilder(world, np.random.default_rng(seed))
        if walkways is None:
            builder.add_floor_plan(layer, ceiling=config['ceiling'] and indoor)
        else:
            builder.add_floor_plan(layer, ceiling=False, floor_styles={'grass': GROUND_STYLES['grass']})
            builder.add_walkways(layer, walkways)
            builder.add_sky(builder.rng)
        world._spec = builder.finish()
        world.finish(scenario, layer.id)
        return world

    @classmethod
    def from_site(cls, site, scenario=None, seed: int = 0, config: dict[str, Any] | None = None) -> SimWorld:
        """Every floor plan of a site plus its GPS layer in one world (see site_world.py)."""
        from intentionnet_bridge.sim.site_world import build_site_world

        return build_site_world(cls, site, scenario, seed, merge_config(WORLD_DEFAULTS, config or {}, 'world config'))

    def finish(self, scenario, default_layer: str) -> None:
        """Take the scenario's obstacles and pedestrians and compile the model (the builders' last step)."""
        for obstacle in load_scenario(scenario, default_layer):
            self.check_layer(obstacle.layer, f'obstacle "{obstacle.name}"')
            self.obstacles[obstacle.name] = obstacle
        self.recompile()

    # -- obstacles -------------------------------------------------------------------------------
    def check_layer(self, layer: str, what: str) -> None:
        """Fail clearly when something names a layer the world does not have."""
        if layer not in self.layers:
            raise WorldError(f'{what}: unknown layer "{layer}" (layers: {", ".join(sorted(self.layers))})')

    def add_obstacle(self, obstacle: Obstacle) -> None:
        """Add furniture or a pedestrian (recompiles the model: do it between episodes, not every step)."""
        self.check_layer(obstacle.layer, f'obstacle "{obstacle.name}"')
        if obstacle.name in self.obstacles:
            raise WorldError(f'obstacle "{obstacle.name}" exists already')
        self.obstacles[obstacle.name] = obstacle
        self.recompile()

    def move_obstacle(self, name: str, pose: Pose2D, layer: str | None = None) -> None:
        """Put an obstacle somewhere else (no recompile: obstacles are mocap bodies)."""
        if name not in self.obstacles:
            raise WorldError(f'no obstacle "{name}" (have: {", ".join(sorted(self.obstacles)) or "none"})')
        obstacle = self.obstacles[name]
        if layer is not None:
            self.check_layer(layer, f'obstacle "{name}"')
            obstacle.layer = layer
        obstacle.pose = pose
        self._place_obstacle(obstacle)

    def advance_pedestrians(self, dt: float, robot: tuple[str, np.ndarray] | None = None) -> None:
        """Walk every pedestrian dt seconds along its path; one that would step into the robot waits.

        `robot`: its layer and footprint points in that layer's frame.
        """
        for obstacle in self.obstacles.values():
            if obstacle.path is None:
                continue
            before = (obstacle.pose, obstacle.travelled)
            obstacle.advance(dt)
            if robot is not None and obstacle.layer == robot[0] and obstacle.contains(robot[1]).any():
                obstacle.pose, obstacle.travelled = before
            self._place_obstacle(obstacle)

    def obstacle_hit(self, layer: str, points: np.ndarray) -> str | None:
        """The name of the first obstacle on `layer` that any of the points (layer frame) touches."""
        for obstacle in self.obstacles.values():
            if obstacle.layer == layer and obstacle.contains(points).any():
                return obstacle.name
        return None

    def _place_obstacle(self, obstacle: Obstacle) -> None:
        """Copy an obstacle's pose into its mocap body."""
        layer = self.layers[obstacle.layer]
        pose = layer.to_world_pose(obstacle.pose)
        mocap = self.model.body(f'obstacle:{obstacle.name}').mocapid[0]
        self.data.mocap_pos[mocap] = (pose.x, pose.y, layer.z)
        self.data.mocap_quat[mocap] = (math.cos(pose.yaw / 2), 0.0, 0.0, math.sin(pose.yaw / 2))

    # -- model -----------------------------------------------------------------------------------
    def recompile(self) -> None:
        """Compile the static world plus the current obstacles into a fresh model and data."""
        spec = self._spec.copy()
        for obstacle in self.obstacles.values():
            add_obstacle_body(spec, obstacle)
        try:
            self.model = spec.compile()
        except ValueError as exc:
            raise WorldError(f'MuJoCo could not compile the world: {exc}') from exc
        extent = max(float(self.model.stat.extent), 1.0)
        self.model.vis.map.znear = 0.03 / extent
        self.model.vis.map.zfar = 150.0 / extent
        self.data = mujoco.MjData(self.model)
        self.cull_ids = np.array([self.model.geom(name).id for name in self.cull_bounds], int)
        self.cull_circles = np.array(list(self.cull_bounds.values()), float).reshape(-1, 3)
        for obstacle in self.obstacles.values():
            self._place_obstacle(obstacle)
        self.version += 1


class WorldBuilder:
    """Adds textured walls, floors and ceilings to an MjSpec, with appearance drawn from one random stream."""

    def __init__(self, world: SimWorld, rng: np.random.Generator):
        self.world = world
        self.rng = rng
        self.spec = mujoco.MjSpec()
        self.spec.visual.quality.offsamples = 0
        self.lighting = make_lighting(rng)
        self._count = 0
        self._add_robot()

    def _name(self, prefix: str) -> str:
        """A unique name for an asset or geom."""
        self._count += 1
        return f'{prefix}_{self._count}'

    def material(self, texture: Texture, uniform: bool) -> str:
        """A material showing a texture; uniform ones repeat per metre (boxes), others use mesh UVs."""
        name = self._name(texture.name)
        height, width = texture.image.shape[:2]
        tex = self.spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, width=width, height=height,
                                    nchannel=3)
        tex.data = texture.image.tobytes()
        repeat = 1.0 / texture.metres if uniform else 1.0
        material = self.spec.add_material(name=name, texrepeat=[repeat, repeat], texuniform=uniform,
                                          specular=float(self.rng.uniform(0.0, 0.3)),
                                          emission=float(self.rng.uniform(0.0, 0.15)),  # regions lit unevenly
                                          shininess=float(self.rng.uniform(0.0, 0.5)))
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
        return name

    def add_mesh(self, mesh: MeshData, material: str, to_world: Pose2D, z: float) -> None:
        """A visual-only mesh geom (collisions are checked on the grid, never on mesh hulls)."""
        if mesh.empty:
            return
        name = self._name('mesh')
        world_xy = transform_points(mesh.vertices[:, :2], to_world.x, to_world.y, to_world.yaw)
        low, high = world_xy.min(axis=0), world_xy.max(axis=0)
        centre = (low + high) / 2
        self.world.cull_bounds[name] = (float(centre[0]), float(centre[1]), float(np.linalg.norm(high - centre)))
        self.spec.add_mesh(name=name, uservert=mesh.vertices.astype(np.float32).ravel().tolist(),
                           userface=mesh.faces.ravel().tolist(),
                           usertexcoord=mesh.texcoords.astype(np.float32).ravel().tolist(),
                           inertia=mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL)
        self.spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, material=material,
                                     pos=[to_world.x, to_world.y, z], quat=_yaw_quat(to_world.yaw),
                                     contype=0, conaffinity=0)

    def add_slab(self, centre: tuple[float, float], size: tuple[float, float], z: float, material: str,
                 to_world: Pose2D, thickness: float = 0.02) -> None:
        """A thin textured box (floor, ceiling, path) whose top or bottom face lies at z."""
        pose = to_world.compose(Pose2D(centre[0], centre[1], 0.0))
        name = self._name('slab')
        self.world.cull_bounds[name] = (pose.x, pose.y, math.hypot(size[0], size[1]) / 2)
        self.spec.worldbody.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX,
                                     size=[size[0] / 2, size[1] / 2, thickness],
                                     pos=[pose.x, pose.y, z], quat=_yaw_quat(pose.yaw), material=material,
                                     contype=0, conaffinity=0)

    def add_floor_plan(self, layer: Layer, ceiling: bool, floor_styles: dict | None = None) -> None:
        """Walls, floor and ceiling of one floor plan, one mesh and one style per region."""
        grid, config = layer.collision, self.world.config
        segments = wall_segments(grid.blocked, grid.resolution, grid.origin, config['wall_tolerance_m'])
        rows, cols = grid.blocked.shape
        x0, y0 = grid.origin
        x1, y1 = x0 + cols * grid.resolution, y0 + rows * grid.resolution
        region = config['region_m']
        nx, ny = max(1, math.ceil((x1 - x0) / region)), max(1, math.ceil((y1 - y0) / region))
        mid = (segments[:, :2] + segments[:, 2:]) / 2
        ix = np.clip(((mid[:, 0] - x0) / region).astype(int), 0, nx - 1)
        iy = np.clip(((mid[:, 1] - y0) / region).astype(int), 0, ny - 1)
        ceiling_material = self.material(make_texture(self.rng, WALL_STYLES, 'ceiling', 'plaster'), uniform=True)
        for j in range(ny):
            for i in range(nx):
                wall_texture = make_texture(self.rng, WALL_STYLES, 'wall')
                mesh = extrude_segments(segments[(ix == i) & (iy == j)], config['wall_height_m'], 0.0,
                                        wall_texture.metres)
                self.add_mesh(mesh, self.material(wall_texture, uniform=False), layer.to_world, layer.z)
                cx0, cy0 = x0 + i * region, y0 + j * region
                cx1, cy1 = min(cx0 + region, x1), min(cy0 + region, y1)
                floor = self.material(make_texture(self.rng, floor_styles or FLOOR_STYLES, 'floor'), uniform=True)
                centre, size = ((cx0 + cx1) / 2, (cy0 + cy1) / 2), (cx1 - cx0, cy1 - cy0)
                self.add_slab(centre, size, layer.z - 0.02, floor, layer.to_world)
                if ceiling:
                    self.add_slab(centre, size, layer.z + config['wall_height_m'] + 0.02, ceiling_material,
                                  layer.to_world)

    def add_walkways(self, layer: Layer, paved: np.ndarray) -> None:
        """Paving on the grid cells of a mask, just above the ground."""
        grid = layer.collision
        paving = make_texture(self.rng, GROUND_STYLES, 'walkway', 'paving')
        mesh = flat_polygon(mask_polygons(paved, grid.resolution, grid.origin), 0.005, paving.metres)
        self.add_mesh(mesh, self.material(paving, uniform=False), layer.to_world, layer.z)

    def _add_robot(self) -> None:
        """The Spot-sized mocap body with its three cameras (left, center, right)."""
        cameras, robot = self.world.config['cameras'], self.world.config['robot']
        body = self.spec.worldbody.add_body(name='robot', mocap=True)
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[robot['length_m'] / 2, robot['width_m'] / 2, 0.15],
                      pos=[0, 0, 0.4], rgba=[0.95, 0.8, 0.1, 1], group=ROBOT_GROUP, contype=0, conaffinity=0)
        for name, sign in zip(CAMERA_NAMES, (1.0, 0.0, -1.0), strict=True):
            yaw = math.radians(sign * cameras['yaw_deg'])
            pitch = math.radians(cameras['pitch_deg'])
            side = [math.sin(yaw), -math.cos(yaw), 0.0]  # camera +x: to the image's right
            up = [math.sin(pitch) * math.cos(yaw), math.sin(pitch) * math.sin(yaw), math.cos(pitch)]  # pitch > 0: down
            camera = body.add_camera(name=name, pos=[cameras['forward_m'], 0.0, cameras['height_m']])
            camera.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
            camera.alt.xyaxes = side + up
            camera.fovy = cameras['hfov_deg']  # square images by default; SpotSim adjusts for other aspects

    def add_sky(self, rng: np.random.Generator) -> None:
        """A gradient skybox for outdoor worlds (clear to hazy)."""
        top = [float(v) for v in rng.uniform([0.25, 0.45, 0.7], [0.5, 0.65, 0.95])]
        horizon = [float(v) for v in rng.uniform([0.7, 0.75, 0.8], [0.95, 0.95, 1.0])]
        self.spec.add_texture(name='sky', type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                              builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=top, rgb2=horizon,
                              width=256, height=256)

    def finish(self) -> mujoco.MjSpec:
        """Lights and visual settings; the spec is ready to compile with obstacles."""
        light: Lighting = self.lighting
        self.spec.visual.headlight.diffuse = [light.headlight] * 3
        self.spec.visual.headlight.ambient = [light.ambient] * 3
        self.spec.visual.headlight.specular = [0.05] * 3
        self.spec.worldbody.add_light(type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, dir=list(light.direction),
                                      diffuse=list(light.diffuse), castshadow=False, pos=[0, 0, 50])
        return self.spec


def wall_distance(grid: CollisionGrid):
    """A lookup of the distance (m) from a layer-frame point to the nearest blocked cell."""
    from scipy.ndimage import distance_transform_edt

    distance = distance_transform_edt(~grid.blocked) * grid.resolution

    def lookup(x: float, y: float) -> float:
        rows, cols, inside = grid.cells(np.array([[x, y]]))
        return float(distance[rows[0], cols[0]]) if inside[0] else 0.0

    return lookup


def _yaw_quat(yaw: float) -> list[float]:
    """MuJoCo (w, x, y, z) quaternion of a rotation about +z."""
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def add_obstacle_body(spec: mujoco.MjSpec, obstacle: Obstacle) -> None:
    """A mocap body drawing an obstacle: box, bin, table, chair, shelf or pedestrian."""
    body = spec.worldbody.add_body(name=f'obstacle:{obstacle.name}', mocap=True)
    length, width, height = obstacle.size
    rgba = [*obstacle.colour, 1.0]

    def box(hx, hy, hz, x=0.0, y=0.0, z=0.0, colour=rgba):
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[hx, hy, hz], pos=[x, y, z], rgba=colour,
                      contype=0, conaffinity=0)

    if obstacle.kind == 'bin':
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[width / 2, height / 2, 0], pos=[0, 0, height / 2],
                      rgba=rgba, contype=0, conaffinity=0)
    elif obstacle.kind == 'pedestrian':
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[width / 3, height * 0.3, 0],
                      pos=[0, 0, height * 0.45], rgba=rgba, contype=0, conaffinity=0)
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.11, 0, 0], pos=[0, 0, height - 0.11],
                      rgba=[0.85, 0.65, 0.5, 1], contype=0, conaffinity=0)
    elif obstacle.kind == 'table':
        box(length / 2, width / 2, 0.02, z=height - 0.02)
        for sx in (-1, 1):
            for sy in (-1, 1):
                box(0.03, 0.03, height / 2, sx * (length / 2 - 0.05), sy * (width / 2 - 0.05), height / 2)
    elif obstacle.kind == 'chair':
        box(length / 2, width / 2, 0.03, z=0.45)
        box(0.03, width / 2, (height - 0.45) / 2, -length / 2 + 0.03, 0, 0.45 + (height - 0.45) / 2)
        for sx in (-1, 1):
            for sy in (-1, 1):
                box(0.02, 0.02, 0.22, sx * (length / 2 - 0.03), sy * (width / 2 - 0.03), 0.22)
    elif obstacle.kind == 'shelf':
        dark = [c * 0.6 for c in obstacle.colour] + [1.0]
        box(length / 2, width / 2, height / 2, z=height / 2)
        for level in np.linspace(0.3, height - 0.2, 4):
            box(length / 2 + 0.01, width / 2 + 0.01, 0.015, z=float(level), colour=dark)
    else:
        box(length / 2, width / 2, height / 2, z=height / 2)
