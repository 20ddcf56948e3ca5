"""`cmd_vel_mux`: forwards the controller's cmd_vel unless a teleoperator's override is fresh (deadman)."""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.node import Node

from intentionnet_bringup.twist_mux import MuxInput, TwistMux
from intentionnet_common import status
from intentionnet_common.lifecycle import run_node
from intentionnet_common.params import Param, declare

PARAMS = {
    'rate_hz': Param(20.0, 'output rate of cmd_vel', 1.0, 200.0),
    'teleop_timeout_s': Param(0.5, 'deadman: a teleop command older than this no longer overrides', 0.05, 5.0),
    'controller_timeout_s': Param(0.5, 'a controller command older than this is stale: output zero', 0.05, 5.0),
}


class CmdVelMux(Node):
    """Inputs `cmd_vel/teleop` (priority) and `cmd_vel/controller`; output `cmd_vel`."""

    def __init__(self) -> None:
        super().__init__('cmd_vel_mux')
        self.params = declare(self, PARAMS)
        self.mux = TwistMux([MuxInput('teleop', 100, self.params['teleop_timeout_s']),
                             MuxInput('controller', 10, self.params['controller_timeout_s'])])
        self.publisher = self.create_publisher(Twist, 'cmd_vel', 10)
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        for name in ('teleop', 'controller'):
            self.create_subscription(Twist, f'cmd_vel/{name}', lambda m, n=name: self.offer(n, m), 10)
        self.active: str | None = None
        self.create_timer(1.0 / self.params['rate_hz'], self.publish)
        self.create_timer(1.0, self.report)

    def now(self) -> float:
        """Seconds on the node clock (sim time when use_sim_time is set)."""
        return self.get_clock().now().nanoseconds * 1e-9

    def offer(self, name: str, msg: Twist) -> None:
        """Keep the latest command of a source."""
        self.mux.offer(name, self.now(), msg.linear.x, msg.angular.z)

    def publish(self) -> None:
        """Forward the winner, or zero when nothing is fresh."""
        self.active, (linear, angular) = self.mux.select(self.now())
        msg = Twist()
        msg.linear.x, msg.angular.z = linear, angular
        self.publisher.publish(msg)

    def report(self) -> None:
        """Which source drives the robot."""
        level = status.OK if self.active else status.WARN
        self.status_pub.publish(status.make_status(
            self, level, f'source: {self.active or "none (stopped)"}', {'active': self.active or 'none'}))

    def on_shutdown(self) -> None:
        """A last zero command, so the robot does not keep the previous one."""
        self.publisher.publish(Twist())


def main() -> int:
    """Console entry point."""
    return run_node(CmdVelMux)


if __name__ == '__main__':
    sys.exit(main())
