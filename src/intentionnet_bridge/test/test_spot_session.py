"""The Spot backend's call sequence against a fake bosdyn-client that records every call (no robot here)."""

import pytest
from fake_bosdyn import FakeSdk

from intentionnet_bridge.spot import BosdynApi, Credentials, CredentialsError, SpotError, SpotSession, load_credentials
from intentionnet_bridge.spot.robot import SPOT_DEFAULTS

CONFIG = {**SPOT_DEFAULTS, 'hostname': 'spot.local', 'command_horizon_s': 0.5}


def test_start_command_and_shutdown_sequence():
    fake = FakeSdk()
    session = SpotSession(CONFIG, load_credentials(environ={'BOSDYN_CLIENT_USERNAME': 'user',
                                                            'BOSDYN_CLIENT_PASSWORD': 'secret'}), fake.api())
    session.start()
    assert fake.names() == [
        'create_standard_sdk', 'create_robot', 'authenticate', 'wait_for_sync', 'ensure_client', 'LeaseKeepAlive',
        'ensure_client', 'EstopEndpoint', 'force_simple_setup', 'EstopKeepAlive', 'ensure_client', 'ensure_client',
        'power_on', 'blocking_stand']
    assert fake.calls[2] == ('authenticate', 'user', 'secret')
    assert ('LeaseKeepAlive', True, True) in fake.calls
    session.velocity(0.8, 0.1, -0.3, now=1000.0)
    name, command, end_time, endpoint = fake.calls[-1]
    assert name == 'robot_command' and command == ('velocity', 0.8, 0.1, -0.3)
    assert end_time == pytest.approx(1000.5) and endpoint == 'timesync-endpoint'
    pose, velocity = session.odometry()
    assert (pose.x, pose.y, pose.yaw) == pytest.approx((2.0, 3.0, 0.5))
    assert velocity == pytest.approx([1.0, 0.0, 0.2])  # the odom-frame velocity seen from the body
    del fake.calls[:]
    session.shutdown()
    assert fake.names() == ['robot_command', 'power_off', 'estop.shutdown', 'lease.shutdown', 'time_sync.stop']
    assert fake.calls[0][1] == ('sit',) and fake.calls[1] == ('power_off', False)
    session.shutdown()  # twice is harmless
    with pytest.raises(SpotError, match='not ready'):
        session.velocity(0.1, 0.0, 0.0)


def test_a_failing_stage_is_named_and_the_robot_is_left_safe():
    fake = FakeSdk(fail_at='blocking_stand')
    session = SpotSession(CONFIG, load_credentials(environ={'BOSDYN_CLIENT_USERNAME': 'u',
                                                            'BOSDYN_CLIENT_PASSWORD': 'p'}), fake.api())
    with pytest.raises(SpotError, match='spot stand failed'):
        session.start()
    assert fake.names()[-5:] == ['robot_command', 'power_off', 'estop.shutdown', 'lease.shutdown',
                                 'time_sync.stop']


def test_authentication_errors_never_show_the_password():
    fake = FakeSdk(fail_at='authenticate')
    session = SpotSession(CONFIG, load_credentials(environ={'BOSDYN_CLIENT_USERNAME': 'u',
                                                            'BOSDYN_CLIENT_PASSWORD': 'hunter2'}), fake.api())
    with pytest.raises(SpotError) as error:
        session.start()
    assert 'hunter2' not in str(error.value) and 'authenticate' in str(error.value)
    assert 'hunter2' not in repr(session._credentials)


def test_credentials_from_a_file_and_clear_errors(tmp_path):
    path = tmp_path / 'spot.yaml'
    path.write_text('username: admin\npassword: pw\n')
    path.chmod(0o600)
    assert load_credentials(str(path)).username == 'admin'
    path.chmod(0o644)
    with pytest.raises(CredentialsError, match='chmod 600'):
        load_credentials(str(path))
    with pytest.raises(CredentialsError, match='BOSDYN_CLIENT_USERNAME'):
        load_credentials(environ={})
    with pytest.raises(SpotError, match='hostname'):
        SpotSession({**CONFIG, 'hostname': ''}, Credentials('a', 'b'))


def test_the_real_sdk_provides_every_entry_point():
    api = BosdynApi.load()
    assert api.RobotCommandBuilder.synchro_velocity_command(v_x=0.1, v_y=0.0, v_rot=0.0) is not None


def test_realsense_cameras_fail_clearly():
    from intentionnet_bridge.spot import CameraError, RealSenseCameras

    with pytest.raises(CameraError, match='three serial numbers'):
        RealSenseCameras(['123', '', '456'])
    try:
        import pyrealsense2  # noqa: F401
    except ImportError:
        with pytest.raises(CameraError, match='pyrealsense2 is not installed'):
            RealSenseCameras(['1', '2', '3'])
