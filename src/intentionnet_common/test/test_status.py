import rclpy

from intentionnet_common import status


def test_status_round_trip_keeps_level_message_and_values():
    rclpy.init()
    try:
        node = rclpy.create_node('status_test')
        for level in (status.OK, status.WARN, status.ERROR, status.STALE):
            array = status.make_status(node, level, 'odometry timed out', {'dropped': 3, 'mode': 'gps'})
            assert status.status_level(array) == level
            assert array.status[0].message == 'odometry timed out'
            assert status.status_values(array) == {'dropped': '3', 'mode': 'gps'}
            assert array.status[0].name == '/status_test'
        node.destroy_node()
    finally:
        rclpy.shutdown()
