"""Two real rclpy nodes in separate processes exchange messages and exit cleanly on SIGINT and SIGTERM."""

import signal
import sys
from pathlib import Path

import pytest
import rclpy
from std_msgs.msg import Int32

from intentionnet_common.testing import node_processes, wait_for

NODES = Path(__file__).parent / 'nodes'


@pytest.mark.parametrize('stop_signal', [signal.SIGINT, signal.SIGTERM])
def test_messages_flow_between_processes_and_nodes_exit_cleanly(stop_signal):
    rclpy.init()
    node = rclpy.create_node('process_test_listener')
    received: list[int] = []
    node.create_subscription(Int32, 'chatter_doubled', lambda m: received.append(m.data), 10)
    try:
        with node_processes([sys.executable, str(NODES / 'counter_talker.py')],
                            [sys.executable, str(NODES / 'doubling_relay.py')]) as (talker, relay):
            wait_for(lambda: len(received) >= 5, 30.0, 'five relayed messages',
                     poll=lambda: rclpy.spin_once(node, timeout_sec=0.05))
            assert all(value % 2 == 0 for value in received)
            assert received == sorted(received)
            assert relay.stop(stop_signal) == 0
            assert talker.stop(stop_signal) == 0
    finally:
        node.destroy_node()
        rclpy.shutdown()


def test_a_failing_test_shows_what_its_nodes_printed_and_leaves_no_log(capsys):
    script = 'import sys, time; print("relay lost its input", file=sys.stderr, flush=True); time.sleep(30)'
    with pytest.raises(AssertionError), node_processes([sys.executable, '-c', script]) as (node,):
        wait_for(lambda: 'lost' in node.log_path.read_text(), 10.0, 'the node to print')
        raise AssertionError('the test failed')
    assert 'relay lost its input' in capsys.readouterr().err
    assert not node.log_path.exists()
