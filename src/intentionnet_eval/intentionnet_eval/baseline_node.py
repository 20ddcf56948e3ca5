"""`baseline_controller_node`: PID or DWA on the learned controller's topics (plan/path in, cmd_vel out)."""

from __future__ import annotations

import sys

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

from intentionnet_common import status
from intentionnet_common.lifecycle import run_node
from intentionnet_common.messages import pose2d_from_msg
from intentionnet_common.params import Param, declare
from intentionnet_eval.baselines.config import PARAM_DOCS, config_from_dict, default_dict, flatten, unflatten
from intentionnet_eval.baselines.runtime import BaselineRunner, LayeredPath, scan_arrays


def parameter_table() -> dict[str, Param]:
    """Every baseline parameter with its default (from the dataclasses), description and range."""
    defaults = flatten(default_dict())
    return {name: Param(defaults[name], *PARAM_DOCS[name]) for name in defaults}


def layered_path(msg: Path) -> LayeredPath:
    """Each pose's layer is its own header.frame_id, or the path's when that is empty."""
    layers = tuple(p.header.frame_id or msg.header.frame_id for p in msg.poses)
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses], dtype=float).reshape(-1, 2)
    return LayeredPath(layers, xy)


class BaselineControllerNode(Node):
    """Subscribes plan/path, localisation/pose, scan, intention/dlm; publishes cmd_vel and ~/status."""

    def __init__(self) -> None:
        super().__init__('baseline_controller')
        self.config = config_from_dict(unflatten(declare(self, parameter_table())), f'{self.get_name()} parameters')
        self.runner = BaselineRunner(self.config)
        self.cmd_pub = self.create_publisher(Twist, 'cmd_vel', 10)
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        latched = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
        self.create_subscription(Path, 'plan/path', lambda m: self.runner.offer_path(layered_path(m)), latched)
        self.create_subscription(PoseStamped, 'localisation/pose', self.on_pose, 10)
        self.create_subscription(LaserScan, 'scan', self.on_scan, qos_profile_sensor_data)
        self.create_subscription(String, 'intention/dlm', lambda m: self.runner.offer_intention(m.data), 10)
        self.create_timer(1.0 / self.config.node.rate_hz, self.tick)
        self.create_timer(1.0, self.report)

    def now(self) -> float:
        """Seconds on the node clock (sim time when use_sim_time is set)."""
        return self.get_clock().now().nanoseconds * 1e-9

    def on_pose(self, msg: PoseStamped) -> None:
        """The estimate in its layer (header.frame_id)."""
        pose = pose2d_from_msg(msg.pose)
        self.runner.offer_pose(self.now(), msg.header.frame_id, pose)

    def on_scan(self, msg: LaserScan) -> None:
        """The scan as angles and ranges in the body frame."""
        self.runner.offer_scan(self.now(), scan_arrays(msg.angle_min, msg.angle_increment, msg.ranges,
                                                       msg.range_min, msg.range_max))

    def tick(self) -> None:
        """One control period."""
        msg = Twist()
        msg.linear.x, msg.angular.z = self.runner.command(self.now())
        self.cmd_pub.publish(msg)

    def report(self) -> None:
        """Method, what it is doing, and progress along the path."""
        state = self.runner.state
        level = status.OK if state in ('driving', 'arrived') else status.WARN
        self.status_pub.publish(status.make_status(self, level, f'{self.config.method}: {state}', {
            'method': self.config.method, 'state': state, 'progress_m': f'{self.runner.progress():.2f}'}))

    def on_shutdown(self) -> None:
        """A last zero command, so the robot does not keep the previous one (SIGINT may have closed the context)."""
        if self.context.ok():
            self.cmd_pub.publish(Twist())


def main() -> int:
    """Console entry point."""
    return run_node(BaselineControllerNode)


if __name__ == '__main__':
    sys.exit(main())
