import math
import sys
from pathlib import Path

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path as PathMsg
from rclpy.qos import QoSDurabilityPolicy, QoSProfile
from std_msgs.msg import String

from intentionnet_common.config import ConfigError
from intentionnet_common.geometry import Pose2D
from intentionnet_common.status import status_values
from intentionnet_common.testing import node_processes, wait_for
from intentionnet_eval.baselines import DWAController, PathFollower, PIDTracker, load_baseline_config, make_baseline
from intentionnet_eval.baselines.config import PARAM_DOCS, config_from_dict, default_dict, flatten, unflatten
from intentionnet_eval.baselines.path import VelocityLimits
from intentionnet_eval.baselines.runtime import BaselineRunner, LayeredPath, scan_arrays

ROOT = Path(__file__).resolve().parents[3]
DT = 0.1


def unicycle(pose: Pose2D, linear: float, angular: float, dt: float = DT) -> Pose2D:
    """Exact integration of a constant (v, w) over dt."""
    return pose.compose(Pose2D(linear * dt, 0.0, angular * dt)) if abs(angular) < 1e-9 else Pose2D(
        pose.x + linear / angular * (math.sin(pose.yaw + angular * dt) - math.sin(pose.yaw)),
        pose.y - linear / angular * (math.cos(pose.yaw + angular * dt) - math.cos(pose.yaw)),
        pose.yaw + angular * dt)


def box_scan(pose: Pose2D, boxes: list[tuple[float, float, float, float]], count: int = 181,
             max_range: float = 10.0) -> tuple[np.ndarray, np.ndarray]:
    """A 180-degree scan of axis-aligned boxes (xmin, ymin, xmax, ymax), by slab ray-box intersection."""
    angles = np.linspace(-math.pi / 2, math.pi / 2, count)
    world = angles + pose.yaw
    dx, dy = np.cos(world), np.sin(world)
    ranges = np.full(count, np.inf)
    with np.errstate(divide='ignore', invalid='ignore'):
        for x0, y0, x1, y1 in boxes:
            tx = np.stack([(x0 - pose.x) / dx, (x1 - pose.x) / dx])
            ty = np.stack([(y0 - pose.y) / dy, (y1 - pose.y) / dy])
            near = np.maximum(np.nanmin(tx, axis=0), np.nanmin(ty, axis=0))
            far = np.minimum(np.nanmax(tx, axis=0), np.nanmax(ty, axis=0))
            hit = (far >= np.maximum(near, 0.0)) & (near > 0)
            ranges = np.where(hit, np.minimum(ranges, near), ranges)
    return angles, np.where(ranges <= max_range, ranges, np.inf)


def drive(controller, path, start: Pose2D, seconds: float, boxes=()):
    """Closed loop on a unicycle; returns the poses and the commands."""
    controller.set_path(path)
    pose, poses, commands = start, [start], []
    for _ in range(int(seconds / DT)):
        command = controller.step(pose, DT, box_scan(pose, list(boxes)))
        commands.append(command)
        pose = unicycle(pose, *command)
        poses.append(pose)
        if controller.arrived(pose):
            break
    return np.array([[p.x, p.y] for p in poses]), np.array(commands)


def cross_track(xy: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Distance of each point to the polyline."""
    follower = PathFollower(path)
    start, segment = follower.path[:-1], np.diff(follower.path, axis=0)
    t = np.clip(((xy[:, None] - start) * segment).sum(-1) / (segment ** 2).sum(-1), 0, 1)
    return np.linalg.norm(start + segment * t[..., None] - xy[:, None], axis=-1).min(axis=1)


L_PATH = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 8.0]])


def test_pid_tracks_an_l_shaped_path_to_its_end():
    xy, commands = drive(PIDTracker(), L_PATH, Pose2D(0.0, 0.0, 0.0), 60.0)
    assert np.hypot(*(xy[-1] - L_PATH[-1])) < 0.6
    assert cross_track(xy, L_PATH).max() < 0.8
    assert xy[:, 1].max() > 7.0 and np.abs(commands[:, 0]).max() <= 1.0 + 1e-9


def test_pid_respects_acceleration_limits_and_recovers_from_a_wrong_heading():
    limits = VelocityLimits(max_linear_mps=0.8, max_angular_radps=0.9, max_linear_accel=0.5, max_angular_accel=1.0)
    xy, commands = drive(PIDTracker(limits=limits), L_PATH, Pose2D(0.0, 1.0, math.pi), 80.0)
    assert np.hypot(*(xy[-1] - L_PATH[-1])) < 0.6
    assert np.abs(np.diff(commands[:, 0])).max() <= 0.5 * DT + 1e-9
    assert np.abs(np.diff(commands[:, 1])).max() <= 1.0 * DT + 1e-9
    assert commands[:, 0].max() <= 0.8 + 1e-9 and np.abs(commands[:, 1]).max() <= 0.9 + 1e-9


STRAIGHT = np.array([[0.0, 0.0], [14.0, 0.0]])
OBSTACLE = (5.5, -0.5, 6.5, 0.5)  # a 1 m box straddling the path


def footprint_gap(xy_yaw: np.ndarray, box) -> float:
    """Smallest distance from the robot's rectangle (1.1 x 0.5 m) to the box, sampled along the run."""
    x0, y0, x1, y1 = box
    corners = np.array([[x, y] for x in np.linspace(x0, x1, 11) for y in np.linspace(y0, y1, 11)])
    gaps = []
    for x, y, yaw in xy_yaw:
        c, s = math.cos(yaw), math.sin(yaw)
        local = (corners - [x, y]) @ np.array([[c, -s], [s, c]])
        gaps.append(np.hypot(np.maximum(np.abs(local[:, 0]) - 0.55, 0),
                             np.maximum(np.abs(local[:, 1]) - 0.25, 0)).min())
    return float(min(gaps))


def run_with_yaw(controller, path, boxes, seconds=60.0):
    controller.set_path(path)
    pose, trace = Pose2D(0.0, 0.0, 0.0), []
    for _ in range(int(seconds / DT)):
        pose = unicycle(pose, *controller.step(pose, DT, box_scan(pose, boxes)))
        trace.append((pose.x, pose.y, pose.yaw))
        if controller.arrived(pose):
            break
    return np.array(trace)


def test_dwa_goes_around_an_obstacle_on_a_straight_path_and_reaches_the_end():
    trace = run_with_yaw(DWAController(), STRAIGHT, [OBSTACLE])
    assert footprint_gap(trace, OBSTACLE) > 0.05
    assert np.hypot(*(trace[-1, :2] - STRAIGHT[-1])) < 0.6
    assert np.abs(trace[:, 1]).max() > 0.7  # it really left the path to pass


def test_pid_drives_into_the_same_obstacle():
    trace = run_with_yaw(PIDTracker(), STRAIGHT, [OBSTACLE], seconds=12.0)
    assert footprint_gap(trace, OBSTACLE) == 0.0


def test_dwa_without_obstacles_follows_the_l_path():
    xy, _ = drive(DWAController(), L_PATH, Pose2D(0.0, 0.0, 0.0), 60.0)
    assert np.hypot(*(xy[-1] - L_PATH[-1])) < 0.6
    assert cross_track(xy, L_PATH).max() < 1.0


def test_dwa_stops_when_boxed_in():
    controller = DWAController()
    controller.set_path(STRAIGHT)
    pose = Pose2D(0.0, 0.0, 0.0)
    boxes = [(0.7, -2.0, 1.0, 2.0), (-2.0, 0.5, 1.0, 0.8), (-2.0, -0.8, 1.0, -0.5), (-1.0, -2, -0.7, 2)]
    controller.command = (0.5, 0.0)
    for _ in range(20):
        command = controller.step(pose, DT, box_scan(pose, boxes, count=361))
    assert command[0] == pytest.approx(0.0, abs=1e-9)
    assert controller.last_admissible == 0


def test_path_follower_progress_is_monotone_on_a_loop():
    loop = np.array([[0, 0], [4, 0], [4, 4], [0, 4], [0, 0.5]], float)
    follower = PathFollower(loop)
    follower.update(3.9, 0.1)
    assert follower.progress_m == pytest.approx(3.9, abs=0.01)
    follower.update(0.2, 0.2)  # close to the end of the loop, but out of the window: stay near the start side
    assert follower.progress_m < 8.0
    with pytest.raises(ValueError, match='two'):
        PathFollower(np.array([[1.0, 1.0]]))


def test_shipped_config_matches_the_defaults_and_describes_every_parameter():
    config = load_baseline_config(ROOT / 'config' / 'baselines.yaml')
    assert config.to_dict() == default_dict()
    assert set(PARAM_DOCS) == set(flatten(default_dict()))
    assert unflatten(flatten(default_dict())) == default_dict()
    assert isinstance(make_baseline(config, 'pid'), PIDTracker)
    assert isinstance(make_baseline(config), DWAController)


def test_bad_config_names_the_key(tmp_path):
    with pytest.raises(ConfigError, match='method'):
        config_from_dict({'method': 'teb'})
    with pytest.raises(ConfigError, match=r'dwa\.predict_tim'):
        config_from_dict({'dwa': {'predict_tim': 1.0}})
    bad = tmp_path / 'b.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    limits:\n      max_linear_mps: fast\n')
    with pytest.raises(ConfigError, match=r'b.yaml.*limits.max_linear_mps'):
        load_baseline_config(bad)


def test_runner_follows_the_part_of_the_path_on_its_layer_and_stops_when_it_must():
    runner = BaselineRunner(config_from_dict({'method': 'dwa'}))
    assert runner.command(0.0) == (0.0, 0.0) and runner.state == 'waiting for a path'
    layers = ('utm', 'utm', 'lab', 'lab', 'lab')
    runner.offer_path(LayeredPath(layers, np.array([[50, 50], [60, 50], [0, 0], [5, 0], [5, 5]], float)))
    runner.offer_pose(0.0, 'lab', Pose2D(0.0, 0.0, 0.0))
    assert runner.command(0.1) == (0.0, 0.0) and runner.state == 'stale scan'
    scan = scan_arrays(-1.5, 0.01, [np.nan, 0.01, 3.0, 50.0], 0.1, 30.0)
    assert np.isinf(scan[1][[0, 1, 3]]).all() and scan[1][2] == 3.0
    for step in range(1, 6):
        runner.offer_scan(0.1 * step, scan)
        runner.offer_pose(0.1 * step, 'lab', Pose2D(0.0, 0.0, 0.0))
        linear, _ = runner.command(0.1 * step)
    assert linear > 0.0 and runner.state == 'driving'
    np.testing.assert_allclose(runner.controller.follower.path, [[0, 0], [5, 0], [5, 5]])
    assert runner.command(2.0) == (0.0, 0.0) and runner.state == 'stale pose'
    runner.offer_pose(2.0, 'lab_l2', Pose2D(0.0, 0.0, 0.0))
    runner.offer_scan(2.0, scan)
    assert runner.command(2.05) == (0.0, 0.0) and 'no part' in runner.state
    runner.offer_pose(2.1, 'lab', Pose2D(0.0, 0.0, 0.0))
    runner.offer_intention('stop')
    assert runner.command(2.1) == (0.0, 0.0) and runner.state == 'stop intention'


def test_node_drives_on_topics_and_publishes_zero_on_stop_and_on_stale_pose():
    node_script = ROOT / 'src' / 'intentionnet_eval' / 'intentionnet_eval' / 'baseline_node.py'
    command = [sys.executable, str(node_script), '--ros-args', '--params-file',
               str(ROOT / 'config' / 'baselines.yaml'), '-p', 'method:=pid', '-p', 'node.stale_timeout_s:=0.3']
    rclpy.init()
    node = rclpy.create_node('baseline_node_test')
    latched = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
    path_pub = node.create_publisher(PathMsg, 'plan/path', latched)
    pose_pub = node.create_publisher(PoseStamped, 'localisation/pose', 10)
    dlm_pub = node.create_publisher(String, 'intention/dlm', 10)
    commands, statuses = [], []
    node.create_subscription(Twist, 'cmd_vel', lambda m: commands.append((m.linear.x, m.angular.z)), 10)
    node.create_subscription(DiagnosticArray, 'baseline_controller/status', statuses.append, 10)

    def spin():
        rclpy.spin_once(node, timeout_sec=0.02)

    def publish_pose():
        msg = PoseStamped()
        msg.header.frame_id = 'lab'
        msg.pose.orientation.w = 1.0
        pose_pub.publish(msg)

    path = PathMsg()
    path.header.frame_id = 'lab'
    for x, y in [(0.0, 0.0), (5.0, 0.0), (5.0, 5.0)]:
        stamped = PoseStamped()
        stamped.pose.position.x, stamped.pose.position.y = x, y
        path.poses.append(stamped)
    try:
        with node_processes(command) as (process,):
            wait_for(lambda: pose_pub.get_subscription_count() > 0 and dlm_pub.get_subscription_count() > 0
                     and len(commands) > 0, 30.0, 'the baseline node to start', poll=spin)
            path_pub.publish(path)

            def driving():
                publish_pose()
                spin()
                return bool(commands) and commands[-1][0] > 0.05

            wait_for(driving, 10.0, 'a forward command from the PID', poll=spin)
            wait_for(lambda: bool(commands) and commands[-1] == (0.0, 0.0), 5.0, 'zero on a stale pose', poll=spin)
            dlm_pub.publish(String(data='stop'))
            # The stop must land before a fresh pose: else a command that drives could still be in flight below.
            wait_for(lambda: bool(statuses) and status_values(statuses[-1]).get('state') == 'stop intention', 30.0,
                     'the stop intention', poll=spin)
            heard = len(statuses)

            def stopped_while_fresh():
                publish_pose()
                spin()
                return len(statuses) > heard and status_values(statuses[-1]).get('state') == 'stop intention'

            wait_for(stopped_while_fresh, 30.0, 'the status to report the stop intention', poll=spin)
            publish_pose()
            commands.clear()
            wait_for(lambda: len(commands) >= 3, 5.0, 'commands after stop', poll=spin)
            assert all(c == (0.0, 0.0) for c in commands)
            assert process.process.poll() is None
            assert process.stop() == 0
    finally:
        node.destroy_node()
        rclpy.shutdown()
