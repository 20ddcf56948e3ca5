import sys
import time
from pathlib import Path

import pytest
import rclpy

from intentionnet_bringup.orchestrator import Orchestrator, StackError, restart_delay
from intentionnet_bringup.profile import load_profile
from intentionnet_common.config import ConfigError
from intentionnet_common.testing import wait_for

STATUS_NODE = [sys.executable, str(Path(__file__).parent / 'nodes' / 'status_node.py')]


def write_profile(tmp_path, nodes):
    import yaml
    path = tmp_path / 'profile.yaml'
    path.write_text(yaml.safe_dump({'name': 'test', 'startup_timeout_s': 30, 'nodes': nodes}))
    return load_profile(path, tmp_path)


@pytest.fixture
def ros_node():
    rclpy.init()
    node = rclpy.create_node('orchestrator_test')
    yield node
    node.destroy_node()
    rclpy.shutdown()


def spin(node):
    return lambda timeout: rclpy.spin_once(node, timeout_sec=timeout)


def test_profile_problems_are_all_listed(tmp_path):
    import yaml
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({'nodes': [
        {'name': 'a', 'package': 'p'}, {'name': 'b', 'command': ['x'], 'on_exit': 'explode', 'colour': 1},
        {'name': 'c', 'command': ['x'], 'params': ['missing.yaml']}, {'name': 'c', 'command': ['y']}],
        'extra': True}))
    with pytest.raises(ConfigError) as error:
        load_profile(path, tmp_path)
    message = str(error.value)
    for expected in ['unknown key "extra"', 'node "a": needs "package" and "executable"',
                     'node "b": unknown key "colour"', 'on_exit must be one of', 'missing.yaml does not exist']:
        assert expected in message


def test_restart_delay_backs_off_and_caps():
    assert [restart_delay(n) for n in range(7)] == [1, 2, 4, 8, 16, 30, 30]


def test_nodes_start_after_status_and_stop_in_reverse_order(tmp_path, ros_node):
    log = tmp_path / 'shutdown.log'
    profile = write_profile(tmp_path, [
        {'name': 'bridge', 'command': STATUS_NODE, 'parameters': {'shutdown_log': str(log)}},
        {'name': 'controller', 'command': STATUS_NODE, 'parameters': {'shutdown_log': str(log)}}])
    stack = Orchestrator(profile, tmp_path / 'run', ros_node)
    try:
        stack.start(spin(ros_node))
        assert set(stack.last_status) == {'bridge', 'controller'}
        assert stack.poll()
    finally:
        clean = stack.stop()
    assert clean
    assert log.read_text().split() == ['controller', 'bridge']
    assert all(not n.alive() for n in stack.nodes)
    assert (tmp_path / 'run' / 'logs' / 'bridge.log').exists()


def test_a_crashing_node_is_restarted_then_the_stack_gives_up(tmp_path, ros_node):
    # The crash must come well after start() has received a status, or it reads as a death while starting.
    profile = write_profile(tmp_path, [
        {'name': 'flaky', 'command': STATUS_NODE, 'parameters': {'crash_after_s': 5.0},
         'on_exit': 'restart', 'max_restarts': 1}])
    stack = Orchestrator(profile, tmp_path / 'run', ros_node)
    try:
        stack.start(spin(ros_node))
        wait_for(lambda: stack.nodes[0].restarts == 1, 60.0, 'one restart',
                 poll=lambda: (stack.poll(), rclpy.spin_once(ros_node, timeout_sec=0.05)))
        wait_for(lambda: not stack.poll(), 60.0, 'the stack to give up',
                 poll=lambda: rclpy.spin_once(ros_node, timeout_sec=0.05))
        assert 'flaky exited with code 3' in stack.failure
    finally:
        assert not stack.stop()
    assert stack.nodes[0].exit_codes[:2] == [3, 3]


def test_a_node_that_dies_while_starting_is_reported(tmp_path, ros_node):
    profile = write_profile(tmp_path, [{'name': 'broken', 'command': [sys.executable, '-c', 'raise SystemExit(7)']}])
    stack = Orchestrator(profile, tmp_path / 'run', ros_node)
    started = time.monotonic()
    with pytest.raises(StackError, match='broken exited with code 7 while starting'):
        stack.start(spin(ros_node))
    stack.stop()
    assert time.monotonic() - started < 20
