"""localiser_node over real topics: odometry in, poses out; Exit re-anchoring; GPS mode; odometry timeout."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from pyproj import Transformer
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import NavSatFix, NavSatStatus
from std_msgs.msg import String

from intentionnet_common import status
from intentionnet_common.geometry import quaternion_from_yaw, yaw_from_quaternion
from intentionnet_common.testing import node_processes, wait_for

ROOT = Path(__file__).resolve().parents[3]
NODE = Path(__file__).resolve().parents[1] / 'intentionnet_localiser' / 'localiser_node.py'
CONFIG = ROOT / 'config' / 'localiser.yaml'
EXIT_E, EXIT_N = 446_100.0, 4_656_200.0  # an outdoors Exit on the Northwestern campus, UTM 16N


class Probe:
    """The test's side of the topics: publishes odometry, fixes and Exit events, records what comes back."""

    def __init__(self) -> None:
        self.node = rclpy.create_node('localiser_probe')
        self.odom = self.node.create_publisher(Odometry, 'odom', 10)
        self.fix = self.node.create_publisher(NavSatFix, 'gps/fix', 10)
        self.exit = self.node.create_publisher(String, 'plan/exit_crossed', 10)
        self.poses: list[PoseStamped] = []
        self.modes: list[str] = []
        self.statuses: list[DiagnosticArray] = []
        self.node.create_subscription(PoseStamped, 'localisation/pose', self.poses.append, 50)
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(String, 'localisation/mode', lambda m: self.modes.append(m.data), latched)
        self.node.create_subscription(DiagnosticArray, 'localiser/status', self.statuses.append, 10)
        self.time = 1000.0
        self.x = 0.0
        self.stamp = Time()  # of the latest odometry sent

    def answered(self) -> bool:
        """Whether the latest pose is the one for the latest odometry (poses lag on a loaded machine)."""
        return bool(self.poses) and self.poses[-1].header.stamp == self.stamp

    def spin(self) -> None:
        """Deliver what has arrived (spin_once runs one callback: poses would starve the status)."""
        for _ in range(5):
            rclpy.spin_once(self.node, timeout_sec=0.004)

    def walk(self, steps: int, step_m: float = 0.05, x: float | None = None) -> None:
        """Odometry messages 50 ms apart moving along +x of the odom frame (x=NaN sends a bad one)."""
        for _ in range(steps):
            self.time += 0.05
            self.x += step_m if x is None else 0.0
            msg = Odometry()
            msg.header.stamp.sec, msg.header.stamp.nanosec = int(self.time), int(round(self.time % 1 * 1e9))
            msg.header.frame_id, msg.child_frame_id = 'odom', 'base_link'
            msg.pose.pose.position.x = self.x if x is None else x
            o = msg.pose.pose.orientation
            o.x, o.y, o.z, o.w = quaternion_from_yaw(0.0)
            self.odom.publish(msg)
            self.stamp = msg.header.stamp
            self.spin()

    def send_fix(self, easting: float, northing: float) -> None:
        """A good fix (sigma 0.5 m) stamped now."""
        lon, lat = Transformer.from_crs(32616, 4326, always_xy=True).transform(easting, northing)
        msg = NavSatFix()
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(self.time), int(round(self.time % 1 * 1e9))
        msg.latitude, msg.longitude = lat, lon
        msg.status.status = NavSatStatus.STATUS_FIX  # the message's default is STATUS_UNKNOWN
        msg.position_covariance = [0.25, 0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 1.0]
        msg.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
        self.fix.publish(msg)

    def wait(self, condition, what: str, timeout: float = 10.0) -> None:
        """Spin until condition holds."""
        wait_for(condition, timeout, what, poll=self.spin)

    def last_status(self) -> tuple[int, str, dict[str, str]]:
        """Level, message and values of the latest ~/status."""
        last = self.statuses[-1]
        return status.status_level(last), last.status[0].message, status.status_values(last)


@pytest.fixture
def probe():
    rclpy.init()
    probe = Probe()
    yield probe
    probe.node.destroy_node()
    rclpy.shutdown()


def test_odometry_in_poses_out_exit_reanchoring_gps_mode_and_timeout(probe):
    command = [sys.executable, str(NODE), '--ros-args', '--params-file', str(CONFIG),
               '-p', 'initial_layer:=lab_l1', '-p', 'initial_x:=2.0', '-p', 'initial_y:=3.0',
               '-p', f'initial_yaw:={math.pi / 2}', '-p', 'odometry_timeout_s:=0.6', '-p', 'status_rate_hz:=5.0']
    with node_processes(command) as (node,):
        probe.wait(lambda: probe.odom.get_subscription_count() > 0 and probe.exit.get_subscription_count() > 0
                   and probe.fix.get_subscription_count() > 0, 'the localiser to subscribe', 30.0)
        probe.walk(1)
        start = probe.x  # messages sent before the node's side of discovery finished are lost: resend
        wait_for(lambda: probe.poses, 30.0, 'the first pose', poll=lambda: probe.walk(1, step_m=0.0))
        probe.walk(40)  # 2 m forward in odometry, +y in lab_l1 (anchored heading +90 degrees)
        probe.wait(lambda: probe.poses[-1].pose.position.y > 4.999, 'a pose per odometry message')
        pose = probe.poses[-1]
        assert pose.header.frame_id == 'lab_l1'
        assert (pose.pose.position.x, pose.pose.position.y) == pytest.approx((2.0, 3.0 + probe.x - start), abs=1e-6)
        probe.wait(lambda: probe.modes, 'the latched localisation/mode')  # another topic than the poses
        assert probe.modes[-1] == 'odometry'

        probe.walk(1, x=math.nan)
        at_exit = probe.x
        probe.exit.publish(String(data=json.dumps(
            {'exit': 'lab_entrance', 'layer': 'utm', 'x': EXIT_E, 'y': EXIT_N, 'yaw': 0.0})))
        probe.wait(lambda: probe.last_status()[2].get('anchors') == '2' if probe.statuses else False,
                   'the Exit re-anchoring')
        for _ in range(7):  # 7 s of walking east with a good fix each second: GPS mode after 5
            probe.walk(20, step_m=0.06)
            probe.send_fix(EXIT_E + probe.x - at_exit, EXIT_N)
        probe.wait(lambda: probe.modes[-1] == 'gps', 'GPS mode after the good fixes')
        probe.walk(1)
        probe.wait(lambda: probe.answered() and probe.poses[-1].header.frame_id == 'utm', 'a pose in the utm layer')
        last = probe.poses[-1].pose
        assert math.hypot(last.position.x - (EXIT_E + probe.x - at_exit), last.position.y - EXIT_N) < 1.0
        o = last.orientation
        assert abs(yaw_from_quaternion(o.x, o.y, o.z, o.w)) < 0.05

        walked = probe.x - at_exit

        def caught_up() -> bool:  # statuses queue up in the probe: wait for one made after the last step
            values = probe.last_status()[2]
            return values['mode'] == 'gps' and abs(float(values['distance_since_anchor_m']) - walked) < 0.006

        wait_for(caught_up, 10.0, 'a status in GPS mode with the distance walked since the Exit',
                 poll=lambda: probe.walk(1, step_m=0.0))
        level, _, values = probe.last_status()
        assert level == status.OK
        assert values['odom_nan'] == '1' and values['gps_quality'] == 'good' and values['anchors'] == '2'

        probe.wait(lambda: probe.last_status()[0] == status.ERROR, 'the odometry timeout', 5.0)
        assert 'no odometry' in probe.last_status()[1]
        poses, statuses = len(probe.poses), len(probe.statuses)
        probe.wait(lambda: len(probe.statuses) >= statuses + 3, 'three more statuses')
        assert len(probe.poses) == poses  # no poses without odometry
        assert probe.last_status()[0] == status.ERROR
        assert node.stop() == 0


def test_initialpose_places_the_robot_in_the_layer_of_its_frame_id(probe):
    initial = probe.node.create_publisher(PoseWithCovarianceStamped, 'initialpose', 10)
    command = [sys.executable, str(NODE), '--ros-args', '--params-file', str(CONFIG), '-p', 'status_rate_hz:=5.0']
    with node_processes(command) as (node,):
        probe.wait(lambda: probe.odom.get_subscription_count() > 0 and initial.get_subscription_count() > 0,
                   'the localiser to subscribe', 30.0)
        # Until odometry flows the status is ERROR (no odometry): wait for the one that asks for a pose.
        wait_for(lambda: probe.statuses and probe.last_status()[0] == status.WARN, 30.0, 'a WARN status',
                 poll=lambda: probe.walk(1))
        assert 'initial pose' in probe.last_status()[1] and not probe.poses
        msg = PoseWithCovarianceStamped()
        msg.header.frame_id = 'lab_l2'
        msg.pose.pose.position.x, msg.pose.pose.position.y = 7.0, -1.0
        o = msg.pose.pose.orientation
        o.x, o.y, o.z, o.w = quaternion_from_yaw(math.pi)
        msg.pose.covariance[0] = msg.pose.covariance[7] = 0.09
        initial.publish(msg)
        wait_for(lambda: probe.poses, 10.0, 'a pose after initialpose', poll=lambda: probe.walk(1, step_m=0.0))
        probe.walk(20)  # 1 m forward, facing -x
        probe.wait(lambda: probe.poses[-1].pose.position.x < 6.001, 'the pose to follow the odometry')
        pose = probe.poses[-1]
        assert pose.header.frame_id == 'lab_l2'
        assert (pose.pose.position.x, pose.pose.position.y) == pytest.approx((6.0, -1.0), abs=1e-6)
        wait_for(lambda: probe.last_status()[2]['position_std_m'] == '0.35', 10.0, 'sigma 0.3 m + 5% of 1 m',
                 poll=lambda: probe.walk(1, step_m=0.0))
        assert node.stop() == 0


def test_a_wrong_utm_zone_stops_the_node_with_a_clear_message():
    result = subprocess.run([sys.executable, str(NODE), '--ros-args', '-p', 'utm_epsg:=32661'],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 1
    assert 'utm_epsg' in result.stderr and 'not a UTM zone' in result.stderr
