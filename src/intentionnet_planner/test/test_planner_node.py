"""planner_node over real topics: a goal is answered with a path and intentions; Exit crossings; status."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path as PathMsg
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Image, NavSatFix
from std_msgs.msg import Bool, String

from intentionnet_common import status
from intentionnet_common.geometry import quaternion_from_yaw
from intentionnet_common.testing import node_processes, wait_for
from intentionnet_planner.maplite.demo_campus import campus_latlon
from intentionnet_planner.search.config import load_params_files

ROOT = Path(__file__).resolve().parents[3]
NODE = Path(__file__).resolve().parents[1] / 'intentionnet_planner' / 'planner_node.py'
CONFIG = ROOT / 'config' / 'planner.yaml'
PARAMETERS = yaml.safe_load(CONFIG.read_text())['/**']['ros__parameters']
DEMO = ROOT / 'maps' / 'demo_campus'


class Probe:
    """The test's side: publishes poses and a goal, records what the planner says."""

    def __init__(self) -> None:
        self.node = rclpy.create_node('planner_probe')
        self.pose_pub = self.node.create_publisher(PoseStamped, 'localisation/pose', 10)
        self.goal_pub = self.node.create_publisher(PoseStamped, 'goal', 10)
        self.fix_pub = self.node.create_publisher(NavSatFix, 'goal/fix', 10)
        self.words: list[str] = []
        self.crossings: list[dict] = []
        self.paths: list[PathMsg] = []
        self.images: list[Image] = []
        self.statuses: list[DiagnosticArray] = []
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(String, 'intention/dlm', lambda m: self.words.append(m.data), 50)
        self.turning_round: list[bool] = []
        self.node.create_subscription(Bool, 'intention/turn_round', lambda m: self.turning_round.append(m.data), 50)
        self.node.create_subscription(String, 'plan/exit_crossed', lambda m: self.crossings.append(json.loads(m.data)),
                                      10)
        self.node.create_subscription(PathMsg, 'plan/path', self.paths.append, latched)
        self.rules: list[dict] = []
        self.node.create_subscription(String, 'intention/rule', lambda m: self.rules.append(json.loads(m.data)),
                                      latched)
        self.node.create_subscription(Image, 'intention/lpe', self.images.append, qos_profile_sensor_data)
        self.node.create_subscription(DiagnosticArray, 'planner/status', self.statuses.append, 10)

    def spin(self) -> None:
        """Deliver what has arrived."""
        for _ in range(5):
            rclpy.spin_once(self.node, timeout_sec=0.004)

    def pose(self, layer: str, x: float, y: float, yaw: float = 0.0, kind: str = 'pose') -> None:
        """Publish a localisation pose (or a goal) on a layer."""
        msg = PoseStamped()
        msg.header.frame_id = layer
        msg.pose.position.x, msg.pose.position.y = float(x), float(y)
        o = msg.pose.orientation
        o.x, o.y, o.z, o.w = quaternion_from_yaw(yaw)
        (self.pose_pub if kind == 'pose' else self.goal_pub).publish(msg)

    def walk(self, layer: str, start: tuple[float, float], end: tuple[float, float], step: float = 0.5) -> None:
        """Poses every `step` metres from start to end, ~20 per second, words recorded meanwhile."""
        start_xy, end_xy = np.array(start, float), np.array(end, float)
        count = max(int(np.linalg.norm(end_xy - start_xy) / step), 1)
        yaw = float(np.arctan2(*(end_xy - start_xy)[::-1]))
        for x, y in np.linspace(start_xy, end_xy, count + 1):
            self.pose(layer, x, y, yaw)
            deadline = self.node.get_clock().now().nanoseconds + 50_000_000
            while self.node.get_clock().now().nanoseconds < deadline:
                self.spin()

    def status_values(self) -> dict[str, str]:
        return status.status_values(self.statuses[-1]) if self.statuses else {}


def test_planner_answers_a_goal_with_intentions_and_announces_exit_crossings():
    rclpy.init()
    probe = Probe()
    command = [sys.executable, str(NODE), '--ros-args', '--params-file', str(CONFIG), '-p', f'site:={DEMO}']
    try:
        with node_processes(command) as (planner,):
            publishers = (probe.pose_pub, probe.goal_pub, probe.fix_pub)
            wait_for(lambda: min(pub.get_subscription_count() for pub in publishers) > 0 and probe.words, 60.0,
                     'the planner to subscribe and speak', poll=probe.spin)
            assert set(probe.words) == {'stop'}  # no goal yet
            wait_for(lambda: probe.rules, 10.0, 'the latched intention/rule', poll=probe.spin)
            assert probe.rules == [load_params_files([CONFIG]).intention_rule()]   # what a controller checks
            probe.pose('lab_l2', 20.0, 19.5, np.pi)
            probe.pose('lab_l1', 29.25, 30.0, kind='goal')
            wait_for(lambda: probe.paths, 20.0, 'plan/path', poll=probe.spin)
            frames = [pose.header.frame_id for pose in probe.paths[-1].poses]
            assert list(dict.fromkeys(frames)) == ['lab_l2', 'lab_l1']
            probe.pose('lab_l2', 20.0, 19.5, 0.0)   # facing away from the route: turn round, and say it is one
            wait_for(lambda: probe.turning_round and probe.turning_round[-1] and probe.words[-1] in ('left', 'right'),
                     20.0, 'a turn round', poll=probe.spin)
            probe.pose('lab_l2', 20.0, 19.5, np.pi)
            wait_for(lambda: not probe.turning_round[-1] and probe.words[-1] == 'forward', 20.0, 'the turn round done',
                     poll=probe.spin)
            probe.words.clear()
            probe.walk('lab_l2', (20.0, 19.5), (5.0, 19.5))
            # the words come on their own topic and timer: the crossing does not say one was heard on the way
            wait_for(lambda: probe.crossings and 'forward' in probe.words, 30.0, 'plan/exit_crossed and a forward',
                     poll=probe.spin)
            crossing = probe.crossings[0]
            assert crossing['exit'] == 'lab_l1_stairs_w' and crossing['layer'] == 'lab_l1'
            assert abs(crossing['x'] - 5.0) < 0.5 and abs(crossing['y'] - 19.5) < 0.5
            assert abs(abs(crossing['yaw']) - np.pi) < 0.1  # same heading: both floors share the Lab's frame
            assert crossing['from']['layer'] == 'lab_l2' and crossing['from']['x'] < 5.0 + 1.5  # the pose it came from
            assert 'forward' in probe.words and 'left' not in probe.words
            probe.walk('lab_l1', (5.0, 19.5), (24.0, 19.5))
            wait_for(lambda: probe.words and probe.words[-1] == 'left', 30.0, 'the left turn ahead', poll=probe.spin)
            probe.walk('lab_l1', (28.0, 19.8), (29.2, 29.6), step=0.4)
            wait_for(lambda: probe.words and probe.words[-1] == 'stop', 30.0, 'stop at the goal', poll=probe.spin)
            wait_for(lambda: probe.images and float(probe.status_values().get('distance_left_m') or 1e9) < 1.5, 30.0,
                     'an LPE image and a status at the goal', poll=probe.spin)
            image, size = probe.images[-1], PARAMETERS['lpe_size_px']
            assert (image.width, image.height, image.encoding, len(image.data)) == (size, size, 'rgb8', size * size * 3)
            pixels = np.frombuffer(bytes(image.data), np.uint8).reshape(size, size, 3).astype(int)
            red_rows = np.nonzero((pixels[..., 0] > 150) & (pixels[..., 1] < 100) & (pixels[..., 2] < 100))[0]
            blue_rows = np.nonzero((pixels[..., 2] > 150) & (pixels[..., 0] < 100) & (pixels[..., 1] < 100))[0]
            # At the goal the leg's route lies behind (below) the robot, drawn as in the training images, and the
            # walked path shows where the walk left it.
            assert blue_rows.size > size // 4 and blue_rows.min() >= size // 2 - 2
            assert red_rows.size > 0 and red_rows.min() >= size // 2 - 2
            wait_for(lambda: probe.status_values().get('intention') == 'stop', 30.0,  # the status comes at its own rate
                     'a status saying stop', poll=probe.spin)
            values = probe.status_values()
            assert values['active_layer'] == 'lab_l1' and values['exit_crossed'] == 'lab_l1_stairs_w'
            assert values['intention'] == 'stop' and values['replans'] == '1'
            fix = NavSatFix()
            fix.latitude, fix.longitude = campus_latlon(100.0, 70.0)  # on North Walk, east of the Lab
            probe.fix_pub.publish(fix)
            wait_for(lambda: len(probe.paths) > 1, 20.0, 'a new plan/path for the GPS goal', poll=probe.spin)
            frames = list(dict.fromkeys(pose.header.frame_id for pose in probe.paths[-1].poses))
            assert frames == ['lab_l1', 'utm']
            off_route_updates = PARAMETERS['off_route_updates']
            for _ in range(off_route_updates + 3):  # wandered into a room, far from the route: replan from there
                probe.walk('lab_l1', (12.0, 10.0), (12.0, 10.0))
            wait_for(lambda: len(probe.paths) > 2, 20.0, 'a replanned plan/path', poll=probe.spin)
            first = probe.paths[-1].poses[0].pose.position
            assert abs(first.x - 12.0) < 0.5 and abs(first.y - 10.0) < 0.5
            assert planner.stop() == 0
    finally:
        probe.node.destroy_node()
        rclpy.shutdown()
