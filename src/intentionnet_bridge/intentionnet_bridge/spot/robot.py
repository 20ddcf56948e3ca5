"""A bosdyn-client session with the Spot: authenticate, time sync, lease and e-stop keep-alives, power, stand,
short-lived velocity commands (the robot stops by itself when they stop), sit and power off on shutdown."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from intentionnet_bridge.spot.credentials import Credentials
from intentionnet_common.geometry import Pose2D, yaw_from_quaternion

SPOT_DEFAULTS = {'hostname': '', 'command_horizon_s': 0.6, 'estop_timeout_s': 9.0, 'power_timeout_s': 20.0,
                 'stand_timeout_s': 10.0, 'time_sync_timeout_s': 5.0, 'client_name': 'intentionnet_bridge'}


class SpotError(RuntimeError):
    """The Spot session failed at a named stage (connect, authenticate, lease, e-stop, power, stand, command)."""


@dataclass(frozen=True)
class BosdynApi:
    """The bosdyn-client entry points the session uses, gathered so a test can put a recording fake in their place."""

    create_standard_sdk: Any
    LeaseClient: Any
    LeaseKeepAlive: Any
    EstopClient: Any
    EstopEndpoint: Any
    EstopKeepAlive: Any
    RobotCommandClient: Any
    RobotCommandBuilder: Any
    RobotStateClient: Any
    blocking_stand: Any
    get_odom_tform_body: Any

    @classmethod
    def load(cls) -> BosdynApi:
        """The real SDK (imported here so the sim backend never needs it)."""
        import bosdyn.client
        from bosdyn.client.estop import EstopClient, EstopEndpoint, EstopKeepAlive
        from bosdyn.client.frame_helpers import get_odom_tform_body
        from bosdyn.client.lease import LeaseClient, LeaseKeepAlive
        from bosdyn.client.robot_command import RobotCommandBuilder, RobotCommandClient, blocking_stand
        from bosdyn.client.robot_state import RobotStateClient

        return cls(bosdyn.client.create_standard_sdk, LeaseClient, LeaseKeepAlive, EstopClient, EstopEndpoint,
                   EstopKeepAlive, RobotCommandClient, RobotCommandBuilder, RobotStateClient, blocking_stand,
                   get_odom_tform_body)


class SpotSession:
    """Owns the robot from start() to shutdown(); every failure names its stage and leaves the robot safe."""

    def __init__(self, config: dict[str, Any], credentials: Credentials, api: BosdynApi | None = None):
        if not config.get('hostname'):
            raise SpotError('spot hostname is empty: set the spot_hostname parameter')
        self.config = config
        self._credentials = credentials
        self.api = api or BosdynApi.load()
        self.robot = None
        self._lease_keep_alive = None
        self._estop_keep_alive = None
        self._command_client = None
        self._state_client = None
        self.stage = 'idle'
        self.shutdown_errors: list[str] = []

    def _stage(self, name: str, action):
        """Run one start-up stage; on failure stop what started and raise a SpotError naming the stage."""
        self.stage = name
        try:
            return action()
        except Exception as exc:
            self.shutdown()
            detail = '' if name == 'authenticate' else f': {exc}'  # never echo what the login carried
            raise SpotError(f'spot {name} failed ({type(exc).__name__}){detail}') from None

    def start(self) -> None:
        """Connect, authenticate, sync time, take the lease, register an e-stop, power on and stand."""
        api, c = self.api, self.config
        sdk = self._stage('connect', lambda: api.create_standard_sdk(c['client_name']))
        self.robot = self._stage('connect', lambda: sdk.create_robot(c['hostname']))
        robot = self.robot
        self._stage('authenticate', lambda: robot.authenticate(self._credentials.username,
                                                               self._credentials.password))
        self._stage('time sync', lambda: robot.time_sync.wait_for_sync(timeout_sec=c['time_sync_timeout_s']))
        lease_client = self._stage('lease', lambda: robot.ensure_client(api.LeaseClient.default_service_name))
        self._lease_keep_alive = self._stage('lease', lambda: api.LeaseKeepAlive(
            lease_client, must_acquire=True, return_at_exit=True))
        estop_client = self._stage('e-stop', lambda: robot.ensure_client(api.EstopClient.default_service_name))
        endpoint = self._stage('e-stop', lambda: api.EstopEndpoint(estop_client, c['client_name'],
                                                                   c['estop_timeout_s']))
        self._stage('e-stop', endpoint.force_simple_setup)
        self._estop_keep_alive = self._stage('e-stop', lambda: api.EstopKeepAlive(endpoint))
        self._command_client = self._stage('power', lambda: robot.ensure_client(
            api.RobotCommandClient.default_service_name))
        self._state_client = self._stage('power', lambda: robot.ensure_client(
            api.RobotStateClient.default_service_name))
        self._stage('power', lambda: robot.power_on(timeout_sec=c['power_timeout_s']))
        self._stage('stand', lambda: api.blocking_stand(self._command_client, timeout_sec=c['stand_timeout_s']))
        self.stage = 'ready'

    def velocity(self, forward: float, lateral: float, angular: float, now: float | None = None) -> None:
        """Walk at this body velocity until a fraction of a second from now (the robot stops if no command follows)."""
        if self.stage != 'ready':
            raise SpotError(f'spot is not ready to walk (stage: {self.stage})')
        end = (time.time() if now is None else now) + self.config['command_horizon_s']
        command = self.api.RobotCommandBuilder.synchro_velocity_command(v_x=forward, v_y=lateral, v_rot=angular)
        try:
            self._command_client.robot_command(command, end_time_secs=end,
                                               timesync_endpoint=self.robot.time_sync.endpoint)
        except Exception as exc:
            raise SpotError(f'spot command failed ({type(exc).__name__}): {exc}') from None

    def odometry(self) -> tuple[Pose2D, np.ndarray]:
        """The odom -> body pose (planar) and the body velocity (forward, lateral, yaw rate)."""
        state = self._state_client.get_robot_state()
        kinematics = state.kinematic_state
        pose = self.api.get_odom_tform_body(kinematics.transforms_snapshot)
        yaw = yaw_from_quaternion(pose.rot.x, pose.rot.y, pose.rot.z, pose.rot.w)
        linear, angular = kinematics.velocity_of_body_in_odom.linear, kinematics.velocity_of_body_in_odom.angular
        c, s = math.cos(yaw), math.sin(yaw)
        velocity = np.array([c * linear.x + s * linear.y, -s * linear.x + c * linear.y, angular.z])
        return Pose2D(pose.x, pose.y, yaw), velocity

    def shutdown(self) -> None:
        """Sit, power off, release the e-stop endpoint and the lease; safe to call at any stage, more than once."""
        if self.robot is None:
            return
        if self.stage == 'ready' or self._command_client is not None:
            self._attempt('sit', lambda: self._command_client.robot_command(
                self.api.RobotCommandBuilder.synchro_sit_command()))
            self._attempt('power off', lambda: self.robot.power_off(cut_immediately=False,
                                                       timeout_sec=self.config['power_timeout_s']))
        if self._estop_keep_alive is not None:
            self._attempt('e-stop', self._estop_keep_alive.shutdown)
        if self._lease_keep_alive is not None:
            self._attempt('lease', self._lease_keep_alive.shutdown)
        self._attempt('time sync', self.robot.time_sync.stop)
        self.robot = self._command_client = self._state_client = None
        self._estop_keep_alive = self._lease_keep_alive = None
        self.stage = 'shut down'

    def _attempt(self, step: str, action) -> None:
        """Do one shutdown step; a failure is recorded but must not keep the later steps from running."""
        try:
            action()
        except Exception as exc:
            self.shutdown_errors.append(f'{step}: {type(exc).__name__}: {exc}')
