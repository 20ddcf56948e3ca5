"""A minimal talker for the process test: publishes an increasing count on `chatter` at 20 Hz."""

import sys

from rclpy.node import Node
from std_msgs.msg import Int32

from intentionnet_common.lifecycle import run_node


class CounterTalker(Node):
    """Publishes 0, 1, 2, ... so a receiver can check order and loss."""

    def __init__(self) -> None:
        super().__init__('counter_talker')
        self.publisher = self.create_publisher(Int32, 'chatter', 10)
        self.count = 0
        self.create_timer(0.05, self.tick)

    def tick(self) -> None:
        self.publisher.publish(Int32(data=self.count))
        self.count += 1


if __name__ == '__main__':
    sys.exit(run_node(CounterTalker))
