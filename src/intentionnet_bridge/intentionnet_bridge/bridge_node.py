"""bridge_node: the robot side of the stack, `backend:=sim` (MuJoCo Spot) or `backend:=spot` (the real one).

Thin ROS wrapper: parameters, message conversion and timers; the work is in sim/, spot/ and watchdog.py.
"""

from __future__ import annotations

import math
import time

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, LaserScan, NavSatFix, NavSatStatus

from intentionnet_bridge.watchdog import CommandWatchdog
from intentionnet_common.geometry import Pose2D, quaternion_from_yaw
from intentionnet_common.lifecycle import run_node
from intentionnet_common.messages import pose2d_from_msg
from intentionnet_common.params import Param, declare
from intentionnet_common.status import ERROR, OK, WARN, make_status

CAMERAS = ('left', 'center', 'right')
PARAMETERS = {
    'backend': Param('sim', 'sim (MuJoCo Spot) or spot (the real robot through bosdyn-client)'),
    'watchdog_timeout_s': Param(0.25, 'stop when no cmd_vel arrived for this long (sim: simulated seconds)', 0.05, 5.0),
    'status_rate_hz': Param(1.0, 'rate of ~/status', 0.1, 10.0),
    'image_width': Param(112, 'camera image width (px)', 16, 1920),
    'image_height': Param(112, 'camera image height (px)', 16, 1080),
    # sim
    'site': Param('', 'sim: site bundle directory or site.yaml (give this or map_yaml)'),
    'map_yaml': Param('', 'sim: one map_server floor plan YAML (give this or site)'),
    'scenario': Param('', 'sim: scenario YAML with obstacles and pedestrians (empty: none)'),
    'start': Param('', 'sim: start pose LAYER:X,Y[,YAW] (empty: the roomiest place of the first layer)'),
    'seed': Param(0, 'sim: seed for appearance, noise and drift', 0, 2**31 - 1),
    'dt_s': Param(0.1, 'sim: simulated seconds per step', 0.01, 1.0),
    'real_time_factor': Param(1.0, 'sim: simulated seconds per wall second (above 1 runs faster)', 0.1, 100.0),
    'gps_rate_hz': Param(5.0, 'sim: rate of gps/fix in simulated time', 0.1, 20.0),
    'scan_rate_hz': Param(10.0, 'sim: rate of scan in simulated time (0: no scan)', 0.0, 50.0),
    'gps_datum_lat': Param(math.nan, 'sim with map_yaml: latitude of the map origin (NaN: no GPS)'),
    'gps_datum_lon': Param(math.nan, 'sim with map_yaml: longitude of the map origin (NaN: no GPS)'),
    # spot
    'spot_hostname': Param('', 'spot: robot address'),
    'credentials_file': Param('', 'spot: YAML with username/password (chmod 600); empty: BOSDYN_CLIENT_* variables'),
    'control_rate_hz': Param(20.0, 'spot: velocity command and odometry rate', 1.0, 50.0),
    'command_horizon_s': Param(0.6, 'spot: each velocity command ends this far ahead', 0.1, 2.0),
    'camera_source': Param('realsense', 'spot: realsense (pyrealsense2 by serial) or topics (running drivers)'),
    'camera_serials': Param(['', '', ''], 'spot: RealSense serial numbers, left, center, right'),
    'camera_topics': Param(['left/color/image_raw', 'center/color/image_raw', 'right/color/image_raw'],
                           'spot with camera_source topics: input image topics, left, center, right'),
    'camera_timeout_s': Param(1.0, 'spot: a camera silent for this long stops the robot', 0.1, 10.0),
}


def image_message(image: np.ndarray, stamp: Time, frame_id: str) -> Image:
    """An rgb8 Image from an HxWx3 uint8 array."""
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
    msg.encoding, msg.is_bigendian, msg.step = 'rgb8', 0, int(image.shape[1] * 3)
    msg.data = np.ascontiguousarray(image, np.uint8).tobytes()
    return msg


def odometry_message(pose: Pose2D, velocity, stamp: Time, frame_id: str, child: str) -> Odometry:
    """A planar Odometry: pose in frame_id, twist in the child (body) frame."""
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame_id, child
    msg.pose.pose.position.x, msg.pose.pose.position.y = float(pose.x), float(pose.y)
    q = quaternion_from_yaw(pose.yaw)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = q
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(velocity[0]), float(velocity[1])
    msg.twist.twist.angular.z = float(velocity[2])
    return msg


def time_message(seconds: float) -> Time:
    """builtin_interfaces/Time from float seconds."""
    whole = math.floor(seconds)
    return Time(sec=int(whole), nanosec=int(round((seconds - whole) * 1e9)) % 1_000_000_000)


class BridgeNode(Node):
    """Publishes cameras and odom (and in sim gps/fix, scan, /clock, sim/ground_truth); drives from cmd_vel."""

    def __init__(self, bosdyn_api=None):
        """`bosdyn_api`: the SDK entry points (tests pass a recording fake; None loads bosdyn-client)."""
        super().__init__('bridge_node')
        self.bosdyn_api = bosdyn_api
        self.settings = declare(self, PARAMETERS)
        backend = self.settings['backend']
        if backend not in ('sim', 'spot'):
            raise ValueError(f'parameter backend: unknown backend "{backend}" (expected sim or spot)')
        self.watchdog = CommandWatchdog(self.settings['watchdog_timeout_s'])
        self.image_pubs = [self.create_publisher(Image, f'camera/{name}/image_raw', qos_profile_sensor_data)
                           for name in CAMERAS]
        self.odom_pub = self.create_publisher(Odometry, 'odom', 10)
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        self.create_subscription(Twist, 'cmd_vel', self.on_cmd_vel, 10)
        self.problem: str | None = None
        self.driver = SimDriver(self) if backend == 'sim' else SpotDriver(self)
        self.create_timer(1.0 / self.settings['status_rate_hz'], self.publish_status)

    def on_cmd_vel(self, msg: Twist) -> None:
        """Remember the newest command; the watchdog decides whether it is still fresh."""
        self.watchdog.command(msg.linear.x, msg.linear.y, msg.angular.z, self.driver.now())

    def publish_status(self) -> None:
        """~/status: ERROR with the reason when the robot was stopped by a fault, WARN when commands stopped."""
        values = {'backend': self.settings['backend'], 'watchdog_timeouts': self.watchdog.timeouts,
                  **self.driver.status_values()}
        if self.problem:
            level, message = ERROR, self.problem
        elif not self.watchdog.active(self.driver.now()):
            level, message = WARN, 'no fresh cmd_vel: standing still'
        else:
            level, message = OK, 'driving'
        self.status_pub.publish(make_status(self, level, message, values))

    def on_shutdown(self) -> None:
        """Stop the robot (spot: sit and power off) before the node goes."""
        self.driver.shutdown()


class SimDriver:
    """Steps the MuJoCo Spot on a wall-clock timer at real_time_factor and publishes simulated time on /clock."""

    def __init__(self, node: BridgeNode):
        from intentionnet_bridge.sim_backend import build_sim, parse_pose

        self.node, s = node, node.settings
        self._parse_pose = parse_pose
        self.sim = build_sim(s)
        self.clock_pub = node.create_publisher(Clock, '/clock', 10)
        self.gps_pub = node.create_publisher(NavSatFix, 'gps/fix', 10)  # spot: the GPS receiver's own driver
        self.truth_pub = node.create_publisher(Odometry, 'sim/ground_truth', 10)
        self.scan_pub = node.create_publisher(LaserScan, 'scan', 10) if s['scan_rate_hz'] > 0 else None
        node.create_subscription(PoseStamped, 'sim/teleport', self.on_teleport, 10)
        self.collisions, self.portals, self.last_contact = 0, 0, ''
        self._next_gps = self._next_scan = 0.0
        self._wall_start, self._sim_start = time.monotonic(), self.sim.time
        node.create_timer(s['dt_s'] / s['real_time_factor'], self.tick)

    def now(self) -> float:
        """Simulated seconds (the watchdog and every stamp use them)."""
        return self.sim.time

    def tick(self) -> None:
        """One simulation step: command, move, publish every sensor that is due."""
        forward, lateral, angular = self.node.watchdog.current(self.sim.time)
        info = self.sim.step(forward, angular, lateral)
        if info.collision:
            self.collisions += 1
            self.last_contact = info.contact
        if info.portal:
            self.portals += 1
            self.node.get_logger().info(f'portal {info.portal[0]} -> {info.portal[1]} (now on {info.layer})')
        stamp = time_message(self.sim.time)
        self.clock_pub.publish(Clock(clock=stamp))
        for publisher, image, name in zip(self.node.image_pubs, self.sim.render(), CAMERAS, strict=True):
            publisher.publish(image_message(image, stamp, f'camera_{name}'))
        pose, velocity = self.sim.odometry()
        self.node.odom_pub.publish(odometry_message(pose, velocity, stamp, 'odom', 'base_link'))
        layer, true_pose, true_velocity = self.sim.ground_truth()
        self.truth_pub.publish(odometry_message(true_pose, true_velocity, stamp, layer, 'base_link'))
        s = self.node.settings
        if self.sim.time + 1e-9 >= self._next_gps:
            self._next_gps = self.sim.time + 1.0 / s['gps_rate_hz']
            fix = self.sim.gps_fix()
            if fix is not None:
                self.gps_pub.publish(gps_message(fix, stamp))
        if self.scan_pub is not None and self.sim.time + 1e-9 >= self._next_scan:
            self._next_scan = self.sim.time + 1.0 / s['scan_rate_hz']
            self.scan_pub.publish(scan_message(self.sim.scan(), stamp))

    def on_teleport(self, msg: PoseStamped) -> None:
        """sim/teleport: move the robot to the free pose nearest the asked one where it can turn on the spot (else
        the nearest free one), on the layer in header.frame_id."""
        pose = pose2d_from_msg(msg.pose)
        try:
            pose = self.sim.free_pose_near(msg.header.frame_id, pose.x, pose.y, pose.yaw, room_to_turn=True)
            self.sim.teleport(msg.header.frame_id, pose)
        except ValueError as exc:
            self.node.get_logger().error(f'teleport refused: {exc}')
            return
        self.node.get_logger().info(f'teleported to {msg.header.frame_id}:{pose.x:.2f},{pose.y:.2f},{pose.yaw:.2f}')

    def status_values(self) -> dict[str, object]:
        """Simulation figures for ~/status."""
        layer = self.sim.ground_truth()[0]
        wall = time.monotonic() - self._wall_start
        return {'sim_time_s': f'{self.sim.time:.1f}', 'layer': layer, 'collisions': self.collisions,
                'last_contact': self.last_contact, 'portals': self.portals,
                'real_time_factor': f'{(self.sim.time - self._sim_start) / wall:.2f}' if wall > 0 else '0'}

    def shutdown(self) -> None:
        """Free the renderer."""
        self.sim.close()


def gps_message(fix, stamp: Time) -> NavSatFix:
    """NavSatFix from a simulated GpsFix (status NO_FIX during outages)."""
    msg = NavSatFix()
    msg.header.stamp, msg.header.frame_id = stamp, 'gps'
    msg.status.service = NavSatStatus.SERVICE_GPS
    if not fix.valid:
        msg.status.status = NavSatStatus.STATUS_NO_FIX
        msg.latitude = msg.longitude = msg.altitude = math.nan
        msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        return msg
    msg.status.status = NavSatStatus.STATUS_FIX
    msg.latitude, msg.longitude, msg.altitude = fix.latitude, fix.longitude, 0.0
    variance = fix.sigma_m**2
    msg.position_covariance = [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, 4 * variance]
    msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_APPROXIMATED
    return msg


def scan_message(scan, stamp: Time) -> LaserScan:
    """LaserScan in base_link from a simulated Scan."""
    msg = LaserScan()
    msg.header.stamp, msg.header.frame_id = stamp, 'base_link'
    msg.angle_min, msg.angle_increment = scan.angle_min, scan.angle_increment
    msg.angle_max = scan.angle_min + scan.angle_increment * (len(scan.ranges) - 1)
    msg.range_min, msg.range_max = scan.range_min, scan.range_max
    msg.ranges = scan.ranges.astype(np.float32).tolist()
    return msg


class SpotDriver:
    """Sends short-lived velocity commands to the Spot; stops it when commands or a camera stop."""

    def __init__(self, node: BridgeNode):
        from intentionnet_bridge.spot import RealSenseCameras, SpotSession, load_credentials
        from intentionnet_bridge.spot.robot import SPOT_DEFAULTS

        self.node, s = node, node.settings
        if s['camera_source'] not in ('realsense', 'topics'):
            raise ValueError(f'parameter camera_source: "{s["camera_source"]}" is not realsense or topics')
        self.frames: list[Image | None] = [None, None, None]
        self.stamps: list[float | None] = [None, None, None]
        self.cameras = None
        if s['camera_source'] == 'realsense':
            self.cameras = RealSenseCameras(list(s['camera_serials']), s['image_width'], s['image_height'])
        else:
            for index, topic in enumerate(s['camera_topics']):
                node.create_subscription(Image, topic, lambda msg, i=index: self.on_image(i, msg),
                                         qos_profile_sensor_data)
        config = {**SPOT_DEFAULTS, 'hostname': s['spot_hostname'], 'command_horizon_s': s['command_horizon_s']}
        try:
            self.session = SpotSession(config, load_credentials(s['credentials_file'] or None), node.bosdyn_api)
            self.session.start()
        except (ValueError, RuntimeError):
            if self.cameras is not None:
                self.cameras.close()
            raise
        self._started = time.monotonic()
        node.create_timer(1.0 / s['control_rate_hz'], self.tick)

    def now(self) -> float:
        """Wall-clock seconds."""
        return time.monotonic()

    def on_image(self, index: int, msg: Image) -> None:
        """An image from a running camera driver: relay it and note when it came."""
        self.stamps[index] = time.monotonic()
        self.node.image_pubs[index].publish(msg)

    def camera_fault(self) -> str | None:
        """Which camera has been silent longer than camera_timeout_s (counted from start-up at first)."""
        now, limit = time.monotonic(), self.node.settings['camera_timeout_s']
        for name, stamp in zip(CAMERAS, self.stamps, strict=True):
            if now - (stamp if stamp is not None else self._started) > limit:
                return f'camera {name} delivered nothing for {limit:.1f} s: robot stopped'
        return None

    def tick(self) -> None:
        """Publish camera frames and odometry; command the robot (or stop it on a fault)."""
        stamp = self.node.get_clock().now().to_msg()
        if self.cameras is not None:
            self.cameras.poll()
            for index, (image, seen) in enumerate(zip(self.cameras.latest, self.cameras.stamps, strict=True)):
                if seen is not None and seen != self.stamps[index]:
                    self.stamps[index] = seen
                    self.node.image_pubs[index].publish(image_message(image, stamp, f'camera_{CAMERAS[index]}'))
        self.node.problem = self.camera_fault()
        command = (0.0, 0.0, 0.0) if self.node.problem else self.node.watchdog.current(self.now())
        try:
            self.session.velocity(*command)
            pose, velocity = self.session.odometry()
        except RuntimeError as exc:
            self.node.problem = str(exc)
            self.node.get_logger().error(str(exc), throttle_duration_sec=1.0)
            return
        self.node.odom_pub.publish(odometry_message(pose, velocity, stamp, 'odom', 'base_link'))

    def status_values(self) -> dict[str, object]:
        """Spot figures for ~/status."""
        return {'stage': self.session.stage, 'camera_source': self.node.settings['camera_source']}

    def shutdown(self) -> None:
        """Sit, power off, release e-stop and lease, close the cameras."""
        self.session.shutdown()
        for error in self.session.shutdown_errors:
            self.node.get_logger().error(f'spot shutdown step failed: {error}')
        if self.cameras is not None:
            self.cameras.close()


def main(args=None) -> int:
    """Entry point of bridge_node."""
    return run_node(BridgeNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
