"""controller_node over real topics: commands at the camera rate, zero on stale cameras and on `stop`."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from conftest import save_tiny_checkpoint
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Image
from std_msgs.msg import Bool, String

from intentionnet_common.status import status_values
from intentionnet_common.testing import node_processes, wait_for
from intentionnet_controller.synthetic import scene

ROOT = Path(__file__).resolve().parents[3]
NODE = ROOT / 'install' / 'intentionnet_controller' / 'lib' / 'intentionnet_controller' / 'controller_node'


@pytest.fixture
def ros():
    rclpy.init()
    node = rclpy.create_node('controller_test')
    yield node
    node.destroy_node()
    rclpy.shutdown()


def image(stamp_ns: int, camera: int) -> Image:
    msg = Image()
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp_ns // 10**9, stamp_ns % 10**9
    pixels = scene(0.3, camera, 40, 0)
    msg.height, msg.width, msg.encoding, msg.step = 40, 40, 'rgb8', 120
    msg.data = pixels.tobytes()
    return msg


class ControllerProbe:
    """The test's side of controller_node: cameras and intention in, cmd_vel and status recorded."""

    def __init__(self, ros):
        self.ros, self.received, self.status, self.last_frame = ros, [], {}, 0.0
        ros.create_subscription(Twist, 'cmd_vel', self.received.append, QoSProfile(depth=50))
        ros.create_subscription(DiagnosticArray, 'controller/status',
                                lambda m: self.status.update(status_values(m)), QoSProfile(depth=10))
        self.cameras = [ros.create_publisher(Image, f'camera/{c}/image_raw', qos_profile_sensor_data)
                        for c in ('left', 'center', 'right')]
        self.intention = ros.create_publisher(String, 'intention/dlm', QoSProfile(depth=10))
        self.turn_round = ros.create_publisher(Bool, 'intention/turn_round', QoSProfile(depth=10))

    def spin(self) -> None:
        rclpy.spin_once(self.ros, timeout_sec=0.02)

    def drive(self, word: str, turning_round: bool = False):
        """A poll function: spin, and publish the intention (as the planner does, after whether it is a turn round)
        and a camera set every 0.1 s."""
        def poll() -> None:
            if time.monotonic() - self.last_frame >= 0.1:
                self.last_frame = time.monotonic()
                self.turn_round.publish(Bool(data=turning_round))
                self.intention.publish(String(data=word))
                stamp = time.time_ns()
                for camera, pub in enumerate(self.cameras):
                    pub.publish(image(stamp, camera))
            self.spin()
        return poll


def test_node_commands_and_watchdog(ros, checkpoint):
    probe = ControllerProbe(ros)
    received, status, spin, drive = probe.received, probe.status, probe.spin, probe.drive
    cameras, intention = probe.cameras, probe.intention

    command = [str(NODE), '--ros-args', '-p', f'checkpoint:={checkpoint}', '-p', 'camera_timeout_s:=0.4',
               '-p', 'intention_timeout_s:=0.0', '-p', 'status_rate_hz:=5.0', '-p', 'turn_round_radps:=0.7',
               '-p', 'mirror_average:=true']
    with node_processes(command):
        wait_for(lambda: all(p.get_subscription_count() > 0 for p in [*cameras, intention, probe.turn_round])
                 and ros.count_publishers('cmd_vel') > 0, 60.0, 'controller_node to start', spin)
        wait_for(lambda: 'state' in status, 30.0, 'a status message', spin)
        assert status['mirror_average'] == 'True'

        def moving() -> list[Twist]:
            return [m for m in received if m.linear.x != 0.0 or m.angular.z != 0.0]

        # cmd_vel and the status are separate topics: the commands may arrive after the status that counts them
        wait_for(lambda: status.get('state') == 'driving' and int(status['steps']) > 3 and moving(), 30.0,
                 'driving', drive('forward'))
        assert all(np.isfinite([m.linear.x, m.angular.z]).all() for m in moving())
        received.clear()
        wait_for(lambda: status.get('state') == 'cameras stale', 5.0, 'stale cameras reported', spin)
        wait_for(lambda: len(received) >= 3 and all(m.linear.x == 0.0 and m.angular.z == 0.0 for m in received[-3:]),
                 5.0, 'zero commands while the cameras are stale', spin)
        wait_for(lambda: status.get('state') == 'turning round' and received
                 and (received[-1].linear.x, received[-1].angular.z) == (0.0, 0.7), 30.0,
                 'a turn round on the spot', drive('left', turning_round=True))
        wait_for(lambda: status.get('state') == 'stop', 30.0, 'stop reported', drive('stop'))
        # a frame that came before the word may still have been driven: wait for the zero of the stop itself
        wait_for(lambda: received[-1].linear.x == 0.0 and received[-1].angular.z == 0.0, 30.0,
                 'a zero command after stop', drive('stop'))


def test_node_refuses_to_drive_under_another_intention_rule_than_its_checkpoints(ros, tmp_path):
    """The planner latches the rule it issues words under on intention/rule; a checkpoint trained under another
    commands zero with an ERROR status naming the setting, and drives once the rule is its own."""
    trained = {'max_influence_radius_m': 5.0, 'turn_threshold_deg': 30.0}
    checkpoint = save_tiny_checkpoint(tmp_path / 'decision.pt', intention_rule=trained)
    probe = ControllerProbe(ros)
    status, drive = probe.status, probe.drive('forward')
    rule = ros.create_publisher(String, 'intention/rule',
                                QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    rule.publish(String(data=json.dumps({**trained, 'max_influence_radius_m': 17.0})))

    command = [str(NODE), '--ros-args', '-p', f'checkpoint:={checkpoint}', '-p', 'intention_timeout_s:=0.0',
               '-p', 'status_rate_hz:=5.0']
    with node_processes(command):
        # the latched rule and the first frames travel on separate topics: drive only once the rule has arrived
        wait_for(lambda: 'rule_differences' in status, 60.0, 'the rule received', probe.spin)
        wait_for(lambda: status.get('state') == 'intention rule differs' and int(status['frames']) > 3, 60.0,
                 'the rule refused', drive)
        assert status['rule_differences'] == 'max_influence_radius_m: 5.0 -> 17.0'
        assert probe.received and all(m.linear.x == 0.0 and m.angular.z == 0.0 for m in probe.received)
        rule.publish(String(data=json.dumps(trained)))
        wait_for(lambda: status.get('state') == 'driving', 30.0, 'driving under its own rule', drive)


def test_an_lpe_node_drives_the_image_and_turns_round_to_the_side_of_the_planners_word(ros, tmp_path):
    """An LPE image has no side: the node reads it from intention/dlm while intention/turn_round holds. The image
    steers it, so it drives with no intention/rule even though its data recorded one (as every LPE recording does)."""
    checkpoint = save_tiny_checkpoint(tmp_path / 'lpe.pt', 'intentionnet_lpe',
                                      intention_rule={'turn_threshold_deg': 30.0})
    probe = ControllerProbe(ros)
    lpe = ros.create_publisher(Image, 'intention/lpe', qos_profile_sensor_data)   # as the planner publishes it

    def drive(word: str, turning_round: bool):
        publish = probe.drive(word, turning_round)

        def poll() -> None:
            lpe.publish(image(time.time_ns(), 1))
            publish()
        return poll

    command = [str(NODE), '--ros-args', '-p', f'checkpoint:={checkpoint}', '-p', 'intention_timeout_s:=0.0',
               '-p', 'status_rate_hz:=5.0', '-p', 'turn_round_radps:=0.6', '-p', 'require_intention_rule:=true']
    with node_processes(command):
        wait_for(lambda: lpe.get_subscription_count() > 0 and probe.turn_round.get_subscription_count() > 0, 60.0,
                 'controller_node to start', probe.spin)
        wait_for(lambda: probe.status.get('state') == 'driving' and int(probe.status['steps']) > 3, 60.0,
                 'driving on the LPE image', drive('forward', False))
        wait_for(lambda: probe.status.get('state') == 'turning round' and probe.received
                 and (probe.received[-1].linear.x, probe.received[-1].angular.z) == (0.0, -0.6), 30.0,
                 'a turn round to the right', drive('right', True))


def test_play_republishes_a_bag_on_its_topics(ros, bag):
    received = []
    ros.create_subscription(Twist, 'cmd_vel', received.append, QoSProfile(depth=200))
    ros.create_subscription(String, 'intention/dlm', lambda _: None, QoSProfile(depth=200))
    env = {**os.environ}
    player = subprocess.Popen([sys.executable, '-m', 'intentionnet_bringup.cli', 'play', str(bag), '--rate', '4',
                               '--delay', '30', '--topics', 'cmd_vel', 'intention/dlm'], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    spin = lambda: rclpy.spin_once(ros, timeout_sec=0.05)  # noqa: E731
    try:
        wait_for(lambda: player.poll() is not None, 120.0, 'play to finish', spin)
    finally:
        if player.poll() is None:
            player.kill()
        output = player.communicate()[0]
    assert player.returncode == 0, output
    assert 'published 270 messages' in output  # 135 commands and 135 intentions
    # play starts once both topics are matched and exits once its messages are acknowledged: none is lost
    wait_for(lambda: len(received) == 135, 30.0, 'all 135 commands', spin)
    assert {round(m.linear.x, 3) for m in received} <= {0.6, 0.3}
