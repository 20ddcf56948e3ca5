"""The controller node: three cameras + intention in, cmd_vel out at the camera rate, watchdog, status."""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Image
from std_msgs.msg import Bool, String

from intentionnet_common import status
from intentionnet_common.lifecycle import run_node
from intentionnet_common.messages import stamp_seconds
from intentionnet_common.params import declare

from .controller_core import core_for
from .controller_params import PARAMS
from .images import rgb_from_fields
from .sync import ApproximateSync

CAMERAS = ('left', 'center', 'right')


def image_array(msg: Image):
    """sensor_msgs/Image -> HxWx3 uint8 RGB."""
    return rgb_from_fields(msg.encoding, msg.height, msg.width, msg.step, msg.data)


class ControllerNode(Node):
    """Thin ROS wrapper around ControllerCore and a loaded policy."""

    def __init__(self):
        super().__init__('controller')
        p = declare(self, PARAMS)
        if not p['checkpoint']:
            raise ValueError('parameter "checkpoint" is empty: give the controller checkpoint file')
        import torch

        from . import load_policy

        if p['threads']:
            torch.set_num_threads(p['threads'])
        policy = load_policy(p['checkpoint'], p['device'], p['mirror_average'])
        self.core = core_for(policy, p)
        self.sync = ApproximateSync(list(CAMERAS), p['sync_slop_s'])
        self.cmd_pub = self.create_publisher(Twist, 'cmd_vel', QoSProfile(depth=10))
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', QoSProfile(depth=10))
        for camera in CAMERAS:
            self.create_subscription(Image, f'camera/{camera}/image_raw',
                                     lambda msg, c=camera: self.on_image(c, msg), qos_profile_sensor_data)
        self.lpe = policy.intention_kind == 'lpe'
        if self.lpe:
            self.create_subscription(Image, 'intention/lpe', self.on_lpe, qos_profile_sensor_data)  # as the planner
        else:
            latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self.create_subscription(String, 'intention/rule', self.on_rule, latched)
        self.create_subscription(String, 'intention/dlm', self.on_dlm, QoSProfile(depth=10))
        self.create_subscription(Bool, 'intention/turn_round', lambda msg: self.core.on_turn_round(msg.data),
                                 QoSProfile(depth=10))
        self.create_timer(1.0 / p['watchdog_rate_hz'], self.on_watchdog)
        self.create_timer(1.0 / p['status_rate_hz'], self.on_status)
        self.checkpoint, self.stride = p['checkpoint'], self.core.frame_stride

    def on_dlm(self, msg: String) -> None:
        """The planner's word: the intention of a DLM policy; beside an LPE image, the side of a turn round."""
        if self.lpe:
            self.core.on_planner_word(msg.data.strip())
        else:
            self.core.on_intention(msg.data.strip(), time.monotonic())

    def on_rule(self, msg: String) -> None:
        """The planner's DLM rule: refuse to drive (zero, ERROR status) under another than the checkpoint's."""
        self.core.on_rule_message(msg.data)
        if self.core.rule_conflict:
            self.get_logger().error(f'{self.checkpoint}: the planner\'s DLM rule is not its training rule '
                                    f'({self.core.rule_conflict}; trained -> planner): commanding zero')

    def on_lpe(self, msg: Image) -> None:
        self.core.on_intention(image_array(msg), time.monotonic())

    def on_image(self, camera: str, msg: Image) -> None:
        """Queue the frame; a complete set runs the policy and publishes its command."""
        stamp = stamp_seconds(msg.header.stamp)
        matched = self.sync.add(camera, stamp, msg)
        if matched is None:
            return
        try:
            images = tuple(image_array(matched[1][c]) for c in CAMERAS)
        except ValueError as exc:
            self.get_logger().error(f'bad camera image: {exc}', throttle_duration_sec=5.0)
            return
        self.publish(self.core.on_frame(images, time.monotonic()))

    def on_watchdog(self) -> None:
        command = self.core.watchdog(time.monotonic())
        if command is not None:
            self.publish(command)

    def publish(self, command) -> None:
        twist = Twist()
        twist.linear.x, twist.angular.z = float(command.linear), float(command.angular)
        self.cmd_pub.publish(twist)

    def on_status(self) -> None:
        state, values = self.core.status()
        level = (status.OK if state in ('driving', 'turning round') else
                 status.ERROR if state in ('non-finite output', 'intention rule differs') else status.WARN)
        values.update(checkpoint=self.checkpoint, frame_stride=self.stride,
                      mirror_average=self.core.policy.mirror_average)
        self.status_pub.publish(status.make_status(self, level, state, values))


def main() -> None:
    """Entry point of `controller_node`."""
    raise SystemExit(run_node(ControllerNode))
