import sys
from pathlib import Path

import rclpy
from rosbags.highlevel import AnyReader
from std_msgs.msg import String

from intentionnet_common.testing import RecorderCounts, node_processes, wait_for

RECORDER = Path(__file__).resolve().parents[1] / 'intentionnet_bringup' / 'recorder_node.py'


def test_recorder_writes_a_readable_mcap_bag_of_the_configured_topics(tmp_path):
    bag = tmp_path / 'run_bag'
    rclpy.init()
    node = rclpy.create_node('recorder_test_talker')
    publisher = node.create_publisher(String, 'intention/dlm', 10)
    ignored = node.create_publisher(String, 'not_recorded', 10)
    recorded = RecorderCounts(node, 'bag_recorder/status')
    command = [sys.executable, str(RECORDER), '--ros-args', '-p', f'output:={bag}',
               '-p', 'topics:=[intention/dlm, cmd_vel]', '-p', 'discovery_period_s:=0.1']
    try:
        with node_processes(command) as (recorder,):
            wait_for(lambda: publisher.get_subscription_count() > 0, 30.0, 'the recorder to subscribe',
                     poll=lambda: rclpy.spin_once(node, timeout_sec=0.05))
            for word in ['forward', 'left', 'forward', 'stop']:
                publisher.publish(String(data=word))
                ignored.publish(String(data='x'))
                rclpy.spin_once(node, timeout_sec=0.05)
            # SIGINT drops what the recorder has not taken yet: stop only once it reports all four written.
            wait_for(lambda: recorder.process.poll() is not None or recorded.written('/intention/dlm') >= 4,
                     30.0, 'the recorder to write the 4 words', poll=lambda: rclpy.spin_once(node, timeout_sec=0.05))
            assert recorder.process.poll() is None, 'the recorder died while recording'
            assert recorder.stop() == 0
    finally:
        node.destroy_node()
        rclpy.shutdown()
    with AnyReader([bag]) as reader:
        topics = {c.topic for c in reader.connections}
        words = [reader.deserialize(raw, c.msgtype).data for c, _, raw in reader.messages()]
    assert topics == {'/intention/dlm'}
    assert words == ['forward', 'left', 'forward', 'stop']
