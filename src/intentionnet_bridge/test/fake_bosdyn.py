"""A fake bosdyn-client that records every call, for the Spot backend's tests (no robot here)."""

import math
from types import SimpleNamespace

from intentionnet_bridge.spot import BosdynApi


class FakeSdk:
    """Stands in for bosdyn.client: every call lands in `calls` as (name, details)."""

    def __init__(self, fail_at: str | None = None):
        self.calls: list[tuple] = []
        self.fail_at = fail_at

    def record(self, name: str, *details):
        self.calls.append((name, *details))
        if name == self.fail_at:
            raise RuntimeError(f'{name} refused by the fake robot')

    def names(self) -> list[str]:
        return [call[0] for call in self.calls]

    def api(self) -> BosdynApi:
        sdk = self

        class TimeSync:
            endpoint = 'timesync-endpoint'

            def wait_for_sync(self, timeout_sec):
                sdk.record('wait_for_sync', timeout_sec)

            def stop(self):
                sdk.record('time_sync.stop')

        class Robot:
            time_sync = TimeSync()

            def authenticate(self, username, password):
                sdk.record('authenticate', username, password)

            def ensure_client(self, name):
                sdk.record('ensure_client', name)
                return Client(name)

            def power_on(self, timeout_sec):
                sdk.record('power_on')

            def power_off(self, cut_immediately, timeout_sec):
                sdk.record('power_off', cut_immediately)

        class Client:
            def __init__(self, name):
                self.name = name

            def robot_command(self, command, end_time_secs=None, timesync_endpoint=None):
                sdk.record('robot_command', command, end_time_secs, timesync_endpoint)

            def get_robot_state(self):
                rot = SimpleNamespace(x=0.0, y=0.0, z=math.sin(0.25), w=math.cos(0.25))
                velocity = SimpleNamespace(linear=SimpleNamespace(x=math.cos(0.5), y=math.sin(0.5), z=0.0),
                                           angular=SimpleNamespace(x=0.0, y=0.0, z=0.2))
                return SimpleNamespace(kinematic_state=SimpleNamespace(
                    transforms_snapshot=SimpleNamespace(x=2.0, y=3.0, z=0.0, rot=rot),
                    velocity_of_body_in_odom=velocity))

        def service(name):
            return type(name, (), {'default_service_name': name})

        class Builder:
            @staticmethod
            def synchro_velocity_command(v_x, v_y, v_rot):
                return ('velocity', v_x, v_y, v_rot)

            @staticmethod
            def synchro_sit_command():
                return ('sit',)

        class Sdk:
            def create_robot(self, hostname):
                sdk.record('create_robot', hostname)
                return Robot()

        return BosdynApi(
            create_standard_sdk=lambda name: (sdk.record('create_standard_sdk', name), Sdk())[1],
            LeaseClient=service('lease'),
            LeaseKeepAlive=lambda client, must_acquire, return_at_exit: (
                sdk.record('LeaseKeepAlive', must_acquire, return_at_exit),
                SimpleNamespace(shutdown=lambda: sdk.record('lease.shutdown')))[1],
            EstopClient=service('estop'),
            EstopEndpoint=lambda client, name, timeout: (
                sdk.record('EstopEndpoint', name, timeout),
                SimpleNamespace(force_simple_setup=lambda: sdk.record('force_simple_setup')))[1],
            EstopKeepAlive=lambda endpoint: (sdk.record('EstopKeepAlive'),
                                             SimpleNamespace(shutdown=lambda: sdk.record('estop.shutdown')))[1],
            RobotCommandClient=service('robot-command'),
            RobotCommandBuilder=Builder,
            RobotStateClient=service('robot-state'),
            blocking_stand=lambda client, timeout_sec: sdk.record('blocking_stand'),
            get_odom_tform_body=lambda snapshot: snapshot)
