"""The simulated Spot: velocity-driven body, three cameras, scan, drifting odometry, GPS, ground truth apart."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from intentionnet_bridge.sim.collision import cast_rays, footprint_points, transform_points
from intentionnet_bridge.sim.motion import MOTION_DEFAULTS, VelocityModel, integrate
from intentionnet_bridge.sim.sensors import GPS_DEFAULTS, ODOMETRY_DEFAULTS, GpsFix, GpsModel, OdometryModel
from intentionnet_bridge.sim.world import CAMERA_NAMES, ROBOT_GROUP, SimWorld, WorldError
from intentionnet_common.config import merge_config
from intentionnet_common.geometry import Pose2D, wrap_angle

SIM_DEFAULTS: dict[str, Any] = {
    'dt_s': 0.1,
    'image_width': 112,
    'image_height': 112,
    'seed': 0,
    'motion': MOTION_DEFAULTS,
    'odometry': ODOMETRY_DEFAULTS,
    'gps': GPS_DEFAULTS,
    'scan': {'beams': 270, 'fov_deg': 270.0, 'range_min_m': 0.1, 'range_max_m': 12.0, 'height_m': 0.3},
    'portal_radius_m': 1.5,    # a robot nose-on to a linkway at a map edge stands ~1 m from its Exit
    'exit_radius_m': 1.0,
    'door_alignment': 0.3,     # cos of the heading off a door's outward direction needed to go through it (~73 deg)
}
FREE_POSE_SEARCH_M = 1.5       # how far from the asked point an intervention may set the robot down


@dataclass(frozen=True)
class StepInfo:
    """What happened in one step: the time, a rejected move and what it hit, a portal or layer change."""

    time: float
    collision: bool
    contact: str | None          # 'wall' or the obstacle's name
    layer: str
    pose: Pose2D                 # true pose in the layer's frame
    portal: tuple[str, str] | None = None   # (from exit, to exit) when the robot was moved between floors
    layer_change: tuple[str, str] | None = None


@dataclass(frozen=True)
class Scan:
    """A planar range scan in the robot's frame (LaserScan semantics: inf for no return)."""

    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: np.ndarray


SENSOR_NOISE_STREAM = 1   # reseed's errors: a stream of the caller's key apart from the caller's own rng


class SpotSim:
    """Runs one robot in a SimWorld faster than real time, without ROS."""

    def __init__(self, world: SimWorld, config: dict[str, Any] | None = None):
        self.world = world
        self.config = merge_config(SIM_DEFAULTS, config or {}, 'sim config')
        robot = world.config['robot']
        spacing = min(0.05, min(layer.collision.resolution for layer in world.layers.values()) / 2)
        self._footprint = footprint_points(robot['length_m'], robot['width_m'], spacing)
        self._renderer: mujoco.Renderer | None = None
        self._renderer_version = -1
        self._scene_option = mujoco.MjvOption()
        self._scene_option.geomgroup[ROBOT_GROUP] = 0
        self.rng = np.random.default_rng(self.config['seed'])
        self.velocity_model = VelocityModel(**self.config['motion'])
        self.odometry_model = OdometryModel(**self.config['odometry'], rng=self.rng)
        self.gps_model = GpsModel(self.config['gps'], self.rng)
        first_layer = next(iter(world.layers))
        self.layer, self.pose, self.time = first_layer, Pose2D(0.0, 0.0, 0.0), 0.0
        self.velocity = np.zeros(3)
        self._latched_exit: str | None = None

    # -- episode control ------------------------------------------------------------------------
    def reset(self, layer: str, pose: Pose2D) -> None:
        """Start an episode standing at `pose` on `layer`: time 0, odometry at the origin, GPS errors fresh."""
        self._place(layer, pose, 'reset', latch_doors=True)
        self.time = 0.0
        self.velocity_model.reset()
        self.velocity = np.zeros(3)
        self.odometry_model.reset()
        self.gps_model.reset()

    def reseed(self, *key: int) -> None:
        """Restart the odometry and GPS errors from KEY (a run's seed and index, say), so a run's errors do not depend
        on the runs this simulator drove before it; they are a stream of KEY apart from any rng the caller seeds
        with KEY itself."""
        self.rng = np.random.default_rng([*key, SENSOR_NOISE_STREAM])
        self.odometry_model.rng = self.rng
        self.gps_model.rng = self.rng

    def teleport(self, layer: str, pose: Pose2D) -> None:
        """Move the robot (an intervention); odometry sees the move as if the robot had walked it."""
        before = self.world_pose()
        self._place(layer, pose, 'teleport')
        self.odometry_model.integrate(before.between(self.world_pose()))
        self.velocity_model.reset()
        self.velocity = np.zeros(3)

    def _place(self, layer: str, pose: Pose2D, what: str, latch_doors: bool = False) -> None:
        """Put the robot somewhere free, or fail saying what it would hit. A portal it stands in is latched (no
        bounce back); a door only at a start (`latch_doors`): set down in one by an intervention, it walks out."""
        self.world.check_layer(layer, what)
        contact = self.collision_at(layer, pose)
        if contact is not None:
            raise WorldError(f'{what}: pose ({pose.x:.2f}, {pose.y:.2f}, {pose.yaw:.2f}) on layer "{layer}" '
                             f'collides with {contact}')
        self.layer, self.pose = layer, Pose2D(pose.x, pose.y, wrap_angle(pose.yaw))
        here = self._exit_at(layer, pose)
        self._latched_exit = here if latch_doors or here in self.world.portals else None

    # -- stepping -------------------------------------------------------------------------------
    def step(self, linear: float, angular: float, lateral: float = 0.0) -> StepInfo:
        """Follow a velocity command for dt; a move that would collide is rejected and reported."""
        dt = self.config['dt_s']
        footprint = transform_points(self._footprint, self.pose.x, self.pose.y, self.pose.yaw)
        self.world.advance_pedestrians(dt, (self.layer, footprint))
        velocity = self.velocity_model.update((linear, lateral, angular), dt)
        x, y, yaw = integrate(self.pose.x, self.pose.y, self.pose.yaw, velocity, dt)
        candidate = Pose2D(x, y, wrap_angle(yaw))
        contact = self.collision_at(self.layer, candidate)
        self.time += dt
        if contact is not None:
            self.velocity_model.reset()
            self.velocity = np.zeros(3)
            return StepInfo(self.time, True, contact, self.layer, self.pose)
        self.odometry_model.integrate(self.pose.between(candidate))
        self.pose, self.velocity = candidate, velocity
        portal, layer_change = self._cross_exits()
        self._advance_gps(dt)
        return StepInfo(self.time, False, None, self.layer, self.pose, portal, layer_change)

    def collision_at(self, layer: str, pose: Pose2D) -> str | None:
        """What the robot's footprint would touch at `pose` on `layer`: 'wall', an obstacle's name, or None."""
        points = transform_points(self._footprint, pose.x, pose.y, pose.yaw)
        if self.world.layers[layer].collision.hits(points).any():
            return 'wall'
        return self.world.obstacle_hit(layer, points)

    # -- exits: portals between floors, layer changes at outdoor doors ---------------------------
    def _exit_at(self, layer: str, pose: Pose2D) -> str | None:
        """The portal or outdoors Exit whose disc the robot stands in, if any."""
        for exit_id, (exit_layer, x, y, _) in self.world.portals.items():
            if exit_layer == layer and math.hypot(pose.x - x, pose.y - y) < self.config['portal_radius_m']:
                return exit_id
        for exit_id, map_id, x, y in self.world.layer_exits:
            if layer not in (map_id, 'utm'):
                continue
            here = self._in_layer(map_id, pose, layer)
            if math.hypot(here.x - x, here.y - y) < self.config['exit_radius_m']:
                return exit_id
        return None

    def _in_layer(self, target: str, pose: Pose2D, layer: str) -> Pose2D:
        """A pose on `layer` expressed in the frame of layer `target`."""
        world_pose = self.world.layers[layer].to_world_pose(pose)
        return self.world.layers[target].from_world_pose(world_pose)

    def _cross_exits(self) -> tuple[tuple[str, str] | None, tuple[str, str] | None]:
        """Take a portal or switch between a floor plan and the outdoor layer on entering an Exit's disc."""
        exit_id = self._exit_at(self.layer, self.pose)
        if exit_id is None or exit_id == self._latched_exit:
            self._latched_exit = exit_id
            return None, None
        self._latched_exit = exit_id
        if exit_id in self.world.portals:
            _, _, _, partner = self.world.portals[exit_id]
            target_layer, tx, ty, _ = self.world.portals[partner]
            world_yaw = self.world.layers[self.layer].to_world_pose(self.pose).yaw
            yaw = wrap_angle(world_yaw - self.world.layers[target_layer].to_world.yaw)
            arrival = self.free_pose_near(target_layer, tx, ty, yaw)
            before = self.world_pose()
            self.layer, self.pose, self._latched_exit = target_layer, arrival, partner
            self.odometry_model.integrate(before.between(self.world_pose()))  # as if it had walked the stairs
            return (exit_id, partner), None
        map_id = next(m for e, m, _, _ in self.world.layer_exits if e == exit_id)
        target = 'utm' if self.layer == map_id else map_id
        arrival = self._in_layer(target, self.pose, self.layer)
        if not self._heading_through(exit_id, map_id, leaving=target == 'utm') or \
                self.collision_at(target, arrival) is not None:
            self._latched_exit = None  # not through the door yet (passing by it, or still off the floor plan)
            return None, None
        previous = self.layer
        self.pose, self.layer = arrival, target
        return None, (previous, target)

    def _heading_through(self, exit_id: str, map_id: str, leaving: bool) -> bool:
        """Whether the robot faces out of its floor plan through a door (leaving) or into it (entering); one
        walking along the wall past a door stays where it is."""
        outward = self.world.exit_outward.get(exit_id)
        if outward is None:
            return True
        heading = self._in_layer(map_id, self.pose, self.layer).yaw
        alignment = math.cos(heading - outward)
        limit = self.config['door_alignment']
        return alignment > limit if leaving else alignment < -limit

    def free_pose_near(self, layer: str, x: float, y: float, yaw: float, room_to_turn: bool = False) -> Pose2D:
        """The collision-free pose closest to (x, y) keeping the heading (rings of 0.1 m), else another heading.

        room_to_turn: first the closest pose where the robot can also turn on the spot, as an operator sets it
        down clear of a wall; a route hugging a wall would otherwise put it where its first turn hits again."""
        if room_to_turn:
            for pose in self._poses_near(x, y, (yaw,)):
                if self._can_turn_at(layer, pose):
                    return pose
        for pose in self._poses_near(x, y, (yaw, *(yaw + k * math.pi / 4 for k in (1, -1, 2, -2, 3, -3, 4)))):
            if self.collision_at(layer, pose) is None:
                return pose
        raise WorldError(f'no free pose within {FREE_POSE_SEARCH_M} m of ({x:.2f}, {y:.2f}) on layer "{layer}"')

    def _can_turn_at(self, layer: str, pose: Pose2D) -> bool:
        """Whether the footprint is free at every sixteenth of a turn about the pose."""
        return all(self.collision_at(layer, Pose2D(pose.x, pose.y, pose.yaw + k * math.pi / 8)) is None
                   for k in range(16))

    @staticmethod
    def _poses_near(x: float, y: float, headings: tuple[float, ...]):
        """Candidate poses per heading, in rings of 0.1 m out to FREE_POSE_SEARCH_M around (x, y)."""
        for heading in headings:
            for radius in np.arange(0.0, FREE_POSE_SEARCH_M + 0.01, 0.1):
                for angle in np.linspace(0, 2 * math.pi, max(1, int(radius * 40)), endpoint=False):
                    yield Pose2D(float(x + radius * math.cos(angle)), float(y + radius * math.sin(angle)),
                                 wrap_angle(float(heading)))

    # -- sensors ---------------------------------------------------------------------------------
    def render(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The three camera images (left, center, right), HxWx3 uint8 RGB."""
        world = self.world
        if self._renderer is None or self._renderer_version != world.version:
            if self._renderer is not None:
                self._renderer.close()
            width, height = self.config['image_width'], self.config['image_height']
            set_camera_fov(world.model, world.config['cameras']['hfov_deg'], width, height)
            self._renderer = mujoco.Renderer(world.model, height=height, width=width)
            self._renderer_version = world.version
        pose = self.world_pose()
        mocap = world.model.body('robot').mocapid[0]
        world.data.mocap_pos[mocap] = (pose.x, pose.y, world.layers[self.layer].z)
        world.data.mocap_quat[mocap] = (math.cos(pose.yaw / 2), 0.0, 0.0, math.sin(pose.yaw / 2))
        mujoco.mj_kinematics(world.model, world.data)
        mujoco.mj_camlight(world.model, world.data)
        hidden = world.cull_ids[~self._in_view(pose)]
        world.model.geom_rgba[hidden, 3] = 0.0  # MuJoCo skips invisible geoms: meshes behind the cameras
        images = []
        for name in CAMERA_NAMES:
            self._renderer.update_scene(world.data, camera=name, scene_option=self._scene_option)
            images.append(self._renderer.render())
        world.model.geom_rgba[hidden, 3] = 1.0
        return images[0], images[1], images[2]

    def _in_view(self, pose: Pose2D) -> np.ndarray:
        """Which wall meshes (bounding circles) the three cameras' joint horizontal view can reach."""
        cameras = self.world.config['cameras']
        x = pose.x + cameras['forward_m'] * math.cos(pose.yaw)
        y = pose.y + cameras['forward_m'] * math.sin(pose.yaw)
        circles = self.world.cull_circles
        dx, dy = circles[:, 0] - x, circles[:, 1] - y
        distance = np.hypot(dx, dy)
        half_view = math.radians(cameras['yaw_deg'] + cameras['hfov_deg'] / 2)
        bearing = np.abs((np.arctan2(dy, dx) - pose.yaw + math.pi) % (2 * math.pi) - math.pi)
        spread = np.arcsin(np.clip(circles[:, 2] / np.maximum(distance, 1e-9), 0.0, 1.0))
        return (distance <= circles[:, 2]) | (bearing <= half_view + spread)

    def scan(self) -> Scan:
        """Ray-cast ranges against the walls and obstacles of the current layer."""
        c = self.config['scan']
        fov = math.radians(c['fov_deg'])
        angles = -fov / 2 + np.arange(c['beams']) * fov / max(c['beams'] - 1, 1)
        grid = self.world.layers[self.layer].collision
        ranges = cast_rays(grid, self.pose.x, self.pose.y, self.pose.yaw + angles, c['range_max_m'])
        ranges = self._obstacle_ranges(angles, ranges, c['range_max_m'], grid.resolution / 2)
        ranges[ranges < c['range_min_m']] = np.inf
        return Scan(float(angles[0]), float(angles[1] - angles[0]) if len(angles) > 1 else 0.0,
                    c['range_min_m'], c['range_max_m'], ranges)

    def _obstacle_ranges(self, angles: np.ndarray, ranges: np.ndarray, max_range: float, step: float) -> np.ndarray:
        """Shorten ranges where a ray meets an obstacle on this layer before a wall."""
        nearby = [o for o in self.world.obstacles.values() if o.layer == self.layer
                  and math.hypot(o.pose.x - self.pose.x, o.pose.y - self.pose.y) < max_range + max(o.size[:2])]
        if not nearby:
            return ranges
        distances = np.arange(step, max_range + step / 2, step)
        headings = self.pose.yaw + angles
        samples = (np.array([self.pose.x, self.pose.y]) + np.column_stack([np.cos(headings), np.sin(headings)])
                   [:, None, :] * distances[None, :, None]).reshape(-1, 2)
        hit = np.zeros(len(samples), bool)
        for obstacle in nearby:
            hit |= obstacle.contains(samples)
        hit = hit.reshape(len(angles), len(distances))
        first = np.where(hit.any(axis=1), distances[np.argmax(hit, axis=1)], np.inf)
        return np.minimum(ranges, first)

    def odometry(self) -> tuple[Pose2D, np.ndarray]:
        """Drifting odom -> base_link pose and the measured body velocity (forward, lateral, yaw rate)."""
        scale = 1.0 + self.odometry_model.scale_error
        return self.odometry_model.pose, self.velocity * np.array([scale, scale, 1.0])

    def _advance_gps(self, dt: float) -> None:
        """Let GPS errors evolve with the robot's surroundings."""
        if self.world.gps is None:
            return
        pose = self.world_pose()
        near = self.world.gps.building_distance(pose.x, pose.y) < self.config['gps']['near_building_m']
        self.gps_model.advance(dt, near, self.world.layers[self.layer].indoor)

    def gps_fix(self) -> GpsFix | None:
        """A GPS reading, or None where the world has no GPS reference at all."""
        if self.world.gps is None:
            return None
        pose = self.world_pose()
        return self.gps_model.fix(self.world.gps, pose.x, pose.y, self.world.layers[self.layer].indoor)

    def ground_truth(self) -> tuple[str, Pose2D, np.ndarray]:
        """(layer, true pose in that layer's frame, true body velocity): for evaluation only."""
        return self.layer, self.pose, self.velocity.copy()

    def world_pose(self) -> Pose2D:
        """The true pose in the world frame (all layers share it)."""
        return self.world.layers[self.layer].to_world_pose(self.pose)

    def close(self) -> None:
        """Free the renderer's GL context."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def set_camera_fov(model: mujoco.MjModel, hfov_deg: float, width: int, height: int) -> None:
    """MuJoCo's fov is vertical: derive it from the horizontal fov and the image aspect; allow the image size."""
    vertical = 2 * math.atan(math.tan(math.radians(hfov_deg) / 2) * height / width)
    for name in CAMERA_NAMES:
        model.camera(name).fovy[0] = math.degrees(vertical)
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
