"""bridge_node over real topics: sensors flow, the watchdog stops the robot, teleport works, bad input fails."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import rclpy
from conftest import make_floor_plan
from diagnostic_msgs.msg import DiagnosticArray
from fake_bosdyn import FakeSdk
from geometry_msgs.msg import PoseStamped, Twist, Vector3
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, LaserScan

from intentionnet_common.status import status_values
from intentionnet_common.testing import wait_for
from intentionnet_planner.maplite import write_map_yaml


@pytest.fixture(scope='module')
def map_yaml(tmp_path_factory) -> Path:
    plan = make_floor_plan()
    return write_map_yaml(tmp_path_factory.mktemp('map'), 'plan', plan.free, plan.resolution, plan.origin)


@pytest.fixture
def bridge(map_yaml):
    """An in-process bridge_node (sim, 4x real time) and a probe node that listens to it."""
    from intentionnet_bridge.bridge_node import BridgeNode

    rclpy.init(args=['--ros-args', '-p', f'map_yaml:={map_yaml}', '-p', 'start:=plan:3.0,6.0,0.0',
                     '-p', 'real_time_factor:=4.0', '-p', 'status_rate_hz:=5.0'])
    node, probe = BridgeNode(), rclpy.create_node('probe')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.add_node(probe)
    received = {'images': {}, 'odom': [], 'truth': [], 'clock': [], 'scan': [], 'status': []}
    for name in ('left', 'center', 'right'):
        probe.create_subscription(Image, f'camera/{name}/image_raw',
                                  lambda m, n=name: received['images'].__setitem__(n, m), qos_profile_sensor_data)
    probe.create_subscription(Odometry, 'odom', received['odom'].append, 10)
    probe.create_subscription(Odometry, 'sim/ground_truth', received['truth'].append, 10)
    probe.create_subscription(Clock, '/clock', received['clock'].append, 10)
    probe.create_subscription(LaserScan, 'scan', received['scan'].append, 10)
    probe.create_subscription(DiagnosticArray, 'bridge_node/status', received['status'].append, 10)
    cmd = probe.create_publisher(Twist, 'cmd_vel', 10)
    teleport = probe.create_publisher(PoseStamped, 'sim/teleport', 10)
    yield node, executor, received, cmd, teleport
    node.on_shutdown()
    executor.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.shutdown()


def test_sensors_watchdog_and_teleport(bridge):
    node, executor, received, cmd, teleport = bridge
    spin = lambda: executor.spin_once(timeout_sec=0.05)  # noqa: E731
    wait_for(lambda: len(received['images']) == 3 and received['odom'] and received['truth'] and received['scan'], 60,
             'sensors', spin)
    image = received['images']['center']
    assert (image.encoding, image.width, image.height) == ('rgb8', 112, 112)
    assert received['truth'][-1].header.frame_id == 'plan' and received['odom'][-1].header.frame_id == 'odom'
    wait_for(lambda: cmd.get_subscription_count() > 0 and teleport.get_subscription_count() > 0, 10, 'matching', spin)
    # drive while commands keep coming (for as long as a loaded machine needs to step the simulation that far)
    start_x = received['truth'][-1].pose.pose.position.x

    def drive() -> None:
        cmd.publish(Twist(linear=Vector3(x=1.0)))
        spin()

    wait_for(lambda: received['truth'][-1].pose.pose.position.x > start_x + 0.3
             and received['truth'][-1].twist.twist.linear.x > 0.3, 30, 'the robot to drive forward', drive)
    # commands stop: within the 0.25 s watchdog plus the deceleration, the robot stands still
    sim = node.driver.sim
    wait_for(lambda: sim.velocity[0] < 0.05, 10, 'the robot to stop', spin)
    assert sim.time - node.watchdog.last_command_at < 0.25 + 1.0 / 1.5 + 0.3
    wait_for(lambda: received['truth'][-1].twist.twist.linear.x < 1e-3, 10, 'ground truth at rest', spin)
    wait_for(lambda: received['status'] and int(status_values(received['status'][-1])['watchdog_timeouts']) >= 1, 5,
             'status', spin)
    assert received['clock'][-1].clock.sec > received['clock'][0].clock.sec
    # teleport into the other room
    target = PoseStamped()
    target.header.frame_id = 'plan'
    target.pose.position.x, target.pose.position.y = 15.0, 8.0
    target.pose.orientation.w = 1.0
    teleport.publish(target)
    wait_for(lambda: abs(received['truth'][-1].pose.pose.position.x - 15.0) < 1e-6, 10, 'the teleport', spin)
    assert np.isfinite(received['scan'][-1].ranges).any()


def _run_node(*params: str) -> subprocess.CompletedProcess:
    """Start bridge_node as its own process with parameters; return how it ended."""
    command = [sys.executable, '-m', 'intentionnet_bridge.bridge_node', '--ros-args']
    for param in params:
        command += ['-p', param]
    return subprocess.run(command, capture_output=True, text=True, timeout=60, env=dict(os.environ))


def test_bad_backend_and_unbuildable_world_fail_clearly(tmp_path):
    result = _run_node('backend:=wheelchair')
    assert result.returncode == 1 and 'unknown backend "wheelchair"' in result.stderr
    result = _run_node(f'map_yaml:={tmp_path / "missing.yaml"}')
    assert result.returncode == 1 and 'missing.yaml' in result.stderr
    result = _run_node('backend:=spot', 'camera_source:=topics')
    assert result.returncode == 1 and 'no Spot credentials' in result.stderr


def test_spot_backend_stops_when_a_camera_stops_and_sits_on_shutdown(monkeypatch):
    """backend spot against the recording fake SDK, cameras from topics."""
    from intentionnet_bridge.bridge_node import BridgeNode

    monkeypatch.setenv('BOSDYN_CLIENT_USERNAME', 'operator')
    monkeypatch.setenv('BOSDYN_CLIENT_PASSWORD', 'secret')
    fake = FakeSdk()
    rclpy.init(args=['--ros-args', '-p', 'backend:=spot', '-p', 'spot_hostname:=spot.local',
                     '-p', 'camera_source:=topics', '-p', 'camera_timeout_s:=0.5', '-p', 'status_rate_hz:=10.0'])
    node, probe = BridgeNode(bosdyn_api=fake.api()), rclpy.create_node('probe')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.add_node(probe)
    try:
        spin = lambda: executor.spin_once(timeout_sec=0.02)  # noqa: E731
        inputs = [probe.create_publisher(Image, f'{name}/color/image_raw', qos_profile_sensor_data)
                  for name in ('left', 'center', 'right')]
        relayed, statuses = [], []
        probe.create_subscription(Image, 'camera/right/image_raw', relayed.append, qos_profile_sensor_data)
        probe.create_subscription(DiagnosticArray, 'bridge_node/status', statuses.append, 10)
        cmd = probe.create_publisher(Twist, 'cmd_vel', 10)
        wait_for(lambda: all(p.get_subscription_count() for p in inputs) and cmd.get_subscription_count(), 10,
                 'matching', spin)
        frame = Image(height=2, width=2, encoding='rgb8', step=6, data=bytes(12))

        def velocities():
            return [c[1][1] for c in fake.calls if c[0] == 'robot_command' and c[1][0] == 'velocity']

        def feed(cameras: list) -> None:
            for publisher in cameras:
                publisher.publish(frame)
            cmd.publish(Twist(linear=Vector3(x=0.7)))
            spin()

        wait_for(lambda: relayed and 0.7 in velocities(), 30, 'a relayed image and the commanded velocity',
                 lambda: feed(inputs))
        # the left camera falls silent: the robot is stopped and the status says why
        wait_for(lambda: 'camera left' in (node.problem or '') and velocities()[-1] == 0.0, 30,
                 'the robot stopped for the silent camera', lambda: feed(inputs[1:]))
        wait_for(lambda: statuses and 'camera left' in statuses[-1].status[0].message, 5, 'camera fault', spin)
    finally:
        del fake.calls[:]
        node.on_shutdown()
        assert [c[0] for c in fake.calls] == ['robot_command', 'power_off', 'estop.shutdown', 'lease.shutdown',
                                              'time_sync.stop']
        executor.shutdown()
        node.destroy_node()
        probe.destroy_node()
        rclpy.shutdown()


def test_sim_view_writes_the_three_images(map_yaml, tmp_path, capsys):
    import argparse

    from PIL import Image as PilImage

    from intentionnet_bridge import sim_view_command

    parser = argparse.ArgumentParser()
    sim_view_command.register(parser.add_subparsers())
    png = tmp_path / 'view.png'
    args = parser.parse_args(['sim-view', str(map_yaml), '--pose', 'plan:3,6,0', '--size', '64', '--png', str(png)])
    assert args.func(args) == 0
    assert PilImage.open(png).size == (3 * 64, 64) and 'plan: (3.00, 6.00' in capsys.readouterr().out
    args = parser.parse_args(['sim-view', str(map_yaml), '--pose', 'plan:10,2,0', '--png', str(png)])
    assert args.func(args) == 1 and 'collides with wall' in capsys.readouterr().err
