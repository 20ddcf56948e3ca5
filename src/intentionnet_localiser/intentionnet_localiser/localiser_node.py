"""`localiser_node`: odometry + GPS in, the pose on the map-lite layer out (paper section 5.3)."""

from __future__ import annotations

import math
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import NavSatFix
from std_msgs.msg import String

from intentionnet_common import status
from intentionnet_common.geometry import Pose2D, quaternion_from_yaw
from intentionnet_common.lifecycle import run_node
from intentionnet_common.messages import pose2d_from_msg, stamp_seconds
from intentionnet_common.params import Param, declare
from intentionnet_localiser.gps import GpsFix, horizontal_std
from intentionnet_localiser.localiser import Localiser, LocaliserConfig, config_from_parameters, parse_exit_crossed

_D = LocaliserConfig()  # the tuning defaults live in LocaliserConfig; the table only describes them

PARAMS = {
    'initial_layer': Param('', 'layer of the initial place (`utm` or a local map id); empty: wait for initialpose'),
    'initial_x': Param(0.0, 'initial x in the initial layer (m; UTM easting for `utm`)', -1e7, 1e7),
    'initial_y': Param(0.0, 'initial y in the initial layer (m; UTM northing for `utm`)', -1e7, 1e7),
    'initial_yaw': Param(0.0, 'initial heading in the initial layer (rad, CCW from +x / east)', -math.pi, math.pi),
    'initial_std_m': Param(1.0, 'sigma of the initial place (m); 0 = unknown: outdoors the first GPS fixes place it',
                           0.0, 1e6),
    'utm_epsg': Param(_D.utm_epsg, "EPSG code of the site's UTM zone (326xx north, 327xx south)", 32601, 32760),
    'site_bundle': Param('', 'site.yaml (or its folder): GPS is not used near its Exits that have a gps point'),
    'building_radius_m': Param(20.0, 'radius around a site Exit with a gps point where GPS is not trusted', 0.0, 500.0),
    'gps_denied_zones': Param('', 'more discs where GPS is not trusted: "EASTING,NORTHING,RADIUS; ..." (UTM m)'),
    'gps_enter_count': Param(_D.gps_enter_count, 'usable fixes in a row to switch to GPS mode', 1, 100),
    'gps_exit_count': Param(_D.gps_exit_count, 'unusable fixes in a row to drop back to odometry', 1, 100),
    'gps_timeout_s': Param(_D.gps_timeout_s, 'no usable fix for this long in GPS mode: odometry', 0.1, 60.0),
    'max_horizontal_std_m': Param(_D.max_horizontal_std_m, 'fixes with a larger horizontal sigma are poor',
                                  0.01, 100.0),
    'max_speed_mps': Param(_D.max_speed_mps, 'fastest plausible walk: faster GPS jumps are multipath', 0.1, 20.0),
    'jump_sigma': Param(_D.jump_sigma, 'slack of the jump test in fix sigmas', 0.0, 20.0),
    'odom_drift_fraction': Param(_D.odom_drift_fraction, 'odometry position drift per metre walked', 0.0, 1.0),
    'heading_baseline_m': Param(_D.heading_baseline_m, 'straight stretch to measure the GPS track heading over',
                                0.5, 100.0),
    'heading_min_straightness': Param(_D.heading_min_straightness, 'chord / path length for a straight stretch',
                                      0.5, 1.0),
    'heading_std_rad': Param(_D.heading_std_rad, 'sigma of the heading given with an anchor', 0.0, 4.0),
    'yaw_drift_rad_per_m': Param(_D.yaw_drift_rad_per_m, 'odometry heading drift per metre walked', 0.0, 1.0),
    'max_correction_m': Param(_D.max_correction_m, 'largest position correction by one fix (blend)', 0.01, 100.0),
    'innovation_slack_m': Param(_D.innovation_slack_m, 'a fix further from the pose than jump_sigma combined '
                                'sigmas plus this is inconsistent (sustained multipath)', 0.0, 100.0),
    'gps_reconcile_count': Param(_D.gps_reconcile_count, 'inconsistent but mutually consistent fixes in a row '
                                 'that prove the pose wrong (longer than multipath lasts)', 1, 1000),
    'odometry_reset_slack_m': Param(_D.odometry_reset_slack_m, 'an odometry step longer than max speed plus '
                                    'this is a reset of the odometry source', 0.0, 100.0),
    'odometry_timeout_s': Param(1.0, 'no odometry for this long: status ERROR and no poses', 0.05, 60.0),
    'status_rate_hz': Param(2.0, 'rate of ~/status', 0.1, 20.0),
}


class LocaliserNode(Node):
    """Subscribes `odom`, `gps/fix`, `plan/exit_crossed`, `initialpose`; publishes `localisation/pose`, `/mode`."""

    def __init__(self) -> None:
        super().__init__('localiser')
        self.params = declare(self, PARAMS)
        self.localiser = Localiser(config_from_parameters(self.params))
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.pose_pub = self.create_publisher(PoseStamped, 'localisation/pose', 10)
        self.mode_pub = self.create_publisher(String, 'localisation/mode', latched)
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        self.create_subscription(Odometry, 'odom', self.on_odometry, qos_profile_sensor_data)
        self.create_subscription(NavSatFix, 'gps/fix', self.on_fix, qos_profile_sensor_data)
        self.create_subscription(String, 'plan/exit_crossed', self.on_exit_crossed, 10)
        self.create_subscription(PoseWithCovarianceStamped, 'initialpose', self.on_initial_pose, 10)
        self.started: float | None = None  # set on the first status tick: a sim clock reads 0 until /clock comes
        self.last_odometry: float | None = None
        self.bad_exit_messages = 0
        self.published_mode: str | None = None
        if self.params['initial_layer']:
            p = self.params
            self.localiser.anchor(p['initial_layer'], Pose2D(p['initial_x'], p['initial_y'], p['initial_yaw']),
                                  p['initial_std_m'] if p['initial_std_m'] > 0.0 else math.inf)
        self.publish_mode()
        self.create_timer(1.0 / self.params['status_rate_hz'], self.report)

    def now(self) -> float:
        """Seconds on the node clock."""
        return self.get_clock().now().nanoseconds * 1e-9

    def odometry_age(self) -> float:
        """Seconds since the last odometry arrived (since the first status tick when none has)."""
        if self.started is None:
            self.started = self.now()
        return self.now() - (self.last_odometry if self.last_odometry is not None else self.started)

    def on_odometry(self, msg: Odometry) -> None:
        """Compose the odometry onto the anchor and publish the pose."""
        odom = pose2d_from_msg(msg.pose.pose)
        if not self.localiser.update_odometry(stamp_seconds(msg.header.stamp), odom):
            return
        self.last_odometry = self.now()
        self.publish_mode()
        pose = self.localiser.pose
        if pose is None:
            return
        out = PoseStamped()
        out.header.stamp = msg.header.stamp
        out.header.frame_id = self.localiser.layer
        out.pose.position.x, out.pose.position.y = pose.x, pose.y
        o = out.pose.orientation
        o.x, o.y, o.z, o.w = quaternion_from_yaw(pose.yaw)
        self.pose_pub.publish(out)

    def on_fix(self, msg: NavSatFix) -> None:
        """Grade the fix; in GPS mode it corrects the pose."""
        self.localiser.update_gps(GpsFix(stamp_seconds(msg.header.stamp), msg.latitude, msg.longitude,
                                         msg.status.status, horizontal_std(msg.position_covariance,
                                                                           msg.position_covariance_type)))
        self.publish_mode()

    def on_exit_crossed(self, msg: String) -> None:
        """Re-anchor at the Exit the planner says was crossed."""
        try:
            crossing = parse_exit_crossed(msg.data)
        except ValueError as exc:
            self.bad_exit_messages += 1
            self.get_logger().error(str(exc))
            return
        self.localiser.cross_exit(crossing)
        self.get_logger().info(f'crossed {crossing.exit_id or "an Exit"}: now in {crossing.layer} at '
                               f'({crossing.x:.2f}, {crossing.y:.2f})')
        self.publish_mode()

    def on_initial_pose(self, msg: PoseWithCovarianceStamped) -> None:
        """An operator (RViz) places the robot; the layer is the frame_id, the pose holds at the stamp."""
        if not msg.header.frame_id:
            self.get_logger().error('initialpose: frame_id must name the layer (`utm` or a local map id)')
            return
        p = msg.pose.pose.position
        variance = max(msg.pose.covariance[0], msg.pose.covariance[7])
        std = math.sqrt(variance) if variance > 0.0 else self.params['initial_std_m']
        stamp = stamp_seconds(msg.header.stamp) or None  # an unstamped pose holds now
        self.localiser.anchor(msg.header.frame_id, pose2d_from_msg(msg.pose.pose), std, stamp=stamp)
        self.get_logger().info(f'initial pose in {msg.header.frame_id}: ({p.x:.2f}, {p.y:.2f})')
        self.publish_mode()

    def publish_mode(self) -> None:
        """`gps` or `odometry`, latched, sent again only when it changes."""
        if self.localiser.mode != self.published_mode:
            self.published_mode = self.localiser.mode
            self.mode_pub.publish(String(data=self.localiser.mode))

    def report(self) -> None:
        """ERROR without odometry (the stack must stop), WARN until placed, OK otherwise."""
        loc, age, timeout = self.localiser, self.odometry_age(), self.params['odometry_timeout_s']
        if age > timeout:
            level, message = status.ERROR, f'no odometry for {age:.1f} s (timeout {timeout} s)'
        elif loc.pose is None:
            level, message = status.WARN, 'waiting for an initial pose (initialpose or initial_layer)'
        else:
            level, message = status.OK, f'{loc.mode} in {loc.layer}'
        values = {'mode': loc.mode, 'layer': loc.layer or '', 'anchor_exit': loc.anchor_exit or '',
                  'distance_since_anchor_m': f'{loc.distance_since_anchor_m:.2f}',
                  'position_std_m': f'{loc.position_std_m:.2f}', 'gps_quality': loc.last_fix_quality,
                  'gps_horizontal_std_m': f'{loc.last_fix_std_m:.2f}', 'odometry_age_s': f'{age:.2f}',
                  'heading_offset_rad': '' if loc.heading_offset is None else f'{loc.heading_offset:.4f}',
                  'heading_std_rad': f'{loc.heading_std_rad:.4f}',
                  'bad_exit_messages': self.bad_exit_messages, **vars(loc.counters)}
        self.status_pub.publish(status.make_status(self, level, message, values))


def main() -> int:
    """Console entry point."""
    return run_node(LocaliserNode)


if __name__ == '__main__':
    sys.exit(main())
