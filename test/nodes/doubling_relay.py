"""A minimal relay for the process test: republishes `chatter` doubled on `chatter_doubled`."""

import sys

from rclpy.node import Node
from std_msgs.msg import Int32

from intentionnet_common.lifecycle import run_node


class DoublingRelay(Node):
    """Transforms each message so the test can tell relayed data from the talker's own."""

    def __init__(self) -> None:
        super().__init__('doubling_relay')
        self.publisher = self.create_publisher(Int32, 'chatter_doubled', 10)
        self.create_subscription(Int32, 'chatter', self.relay, 10)

    def relay(self, msg: Int32) -> None:
        self.publisher.publish(Int32(data=2 * msg.data))


if __name__ == '__main__':
    sys.exit(run_node(DoublingRelay))
