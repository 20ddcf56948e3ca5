from builtin_interfaces.msg import Time
from sensor_msgs.msg import Image

from intentionnet_common.messages import message_class, stamp_seconds


def test_message_class_by_type_name():
    assert message_class('sensor_msgs/msg/Image') is Image
    assert message_class('no_such_msgs/msg/Thing') is None


def test_stamp_seconds():
    assert stamp_seconds(Time(sec=3, nanosec=250_000_000)) == 3.25
