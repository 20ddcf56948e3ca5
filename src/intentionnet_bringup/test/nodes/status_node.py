"""A node for orchestrator tests: reports status, can crash on purpose, logs its shutdown order."""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from std_msgs.msg import Int32

from intentionnet_common import status
from intentionnet_common.lifecycle import run_node
from intentionnet_common.params import Param, declare

PARAMS = {
    'crash_after_s': Param(0.0, 'exit with code 3 this many seconds after a status reader appeared (0: never)'),
    'shutdown_log': Param('', 'file to append this node name to on shutdown'),
}


class StatusNode(Node):
    def __init__(self) -> None:
        super().__init__('status_node')
        self.params = declare(self, PARAMS)
        self.watched_since: float | None = None
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        self.count_pub = self.create_publisher(Int32, 'count', 10)
        self.count = 0
        self.create_timer(0.1, self.tick)

    def tick(self) -> None:
        if self.watched_since is None and self.status_pub.get_subscription_count() > 0:
            self.watched_since = time.monotonic()
        crash_after = self.params['crash_after_s']
        if crash_after and self.watched_since and time.monotonic() - self.watched_since > crash_after:
            sys.exit(3)
        self.status_pub.publish(status.make_status(self, status.OK, 'ok', {}))
        self.count_pub.publish(Int32(data=self.count))
        self.count += 1

    def on_shutdown(self) -> None:
        if self.params['shutdown_log']:
            with open(self.params['shutdown_log'], 'a') as log:
                log.write(self.get_name() + '\n')


if __name__ == '__main__':
    sys.exit(run_node(StatusNode))
