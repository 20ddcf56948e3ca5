"""`bag_recorder`: records the configured topics of a run into an MCAP bag (raw CDR, no re-serialisation)."""

from __future__ import annotations

import sys
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data

from intentionnet_bringup.bag_writer import RawBagWriter
from intentionnet_common import status
from intentionnet_common.lifecycle import run_node
from intentionnet_common.messages import message_class
from intentionnet_common.params import Param, declare

PARAMS = {
    'output': Param('', 'folder of the MCAP bag to write (must not exist yet)'),
    'topics': Param(['cmd_vel'], 'topics to record, relative names resolve in the node namespace'),
    'discovery_period_s': Param(0.5, 'how often to look for configured topics that appeared', 0.05, 10.0),
}


class BagRecorder(Node):
    """Subscribes each configured topic as soon as it appears in the graph, with its advertised type."""

    def __init__(self) -> None:
        super().__init__('bag_recorder')
        self.params = declare(self, PARAMS)
        if not self.params['output']:
            raise ValueError('bag_recorder: parameter "output" (the bag folder) is required')
        self.writer = RawBagWriter(Path(self.params['output']))
        self.wanted = {self.resolve_topic_name(t) for t in self.params['topics']}
        self.subscribed: set[str] = set()
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        self.create_timer(self.params['discovery_period_s'], self.discover)
        self.create_timer(1.0, self.report)
        self.report()

    def discover(self) -> None:
        """Subscribe newly advertised wanted topics; sensor-data QoS so no publisher is refused."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.wanted and topic not in self.subscribed and types:
                type_name = types[0]
                self.create_subscription(
                    message_class(type_name), topic,
                    lambda data, t=topic, n=type_name: self.writer.write(
                        t, n, self.get_clock().now().nanoseconds, data),
                    qos_profile_sensor_data, raw=True)
                self.subscribed.add(topic)

    def report(self) -> None:
        """Message counts per topic, and which wanted topics were never seen."""
        missing = sorted(self.wanted - self.subscribed)
        values = {f'count {t}': n for t, n in self.writer.counts.items()}
        values['missing topics'] = ', '.join(missing) or 'none'
        self.status_pub.publish(status.make_status(
            self, status.OK, f'recording {len(self.subscribed)}/{len(self.wanted)} topics', values))

    def on_shutdown(self) -> None:
        """Close the bag so it is readable."""
        self.writer.close()


def main() -> int:
    """Console entry point."""
    return run_node(BagRecorder)


if __name__ == '__main__':
    sys.exit(main())
