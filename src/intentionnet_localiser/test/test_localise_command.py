"""`intentionnet localise` on a bag written here: an outdoor walk with odometry that drifts and good GPS."""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore
from walk import ORIGIN_E, ORIGIN_N, utm

from intentionnet_localiser import localise_command

TYPES = get_typestore(Stores.ROS2_JAZZY)
Time = TYPES.types['builtin_interfaces/msg/Time']
Header = TYPES.types['std_msgs/msg/Header']


def write_walk_bag(path, seconds: float = 40.0) -> None:
    """East at 1.2 m/s; odometry yaw drifts 0.01 rad/s; a fix (sigma 0.5 m) every second."""
    from pyproj import Transformer

    to_latlon = Transformer.from_crs(32616, 4326, always_xy=True)
    rng = np.random.default_rng(0)
    msg = TYPES.types
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        odom_conn = writer.add_connection('/odom', 'nav_msgs/msg/Odometry', typestore=TYPES)
        fix_conn = writer.add_connection('/gps/fix', 'sensor_msgs/msg/NavSatFix', typestore=TYPES)
        ox = oy = yaw = 0.0
        for step in range(1, int(seconds * 20) + 1):
            t = 100.0 + step * 0.05
            ox, oy, yaw = ox + 0.06 * math.cos(yaw), oy + 0.06 * math.sin(yaw), yaw + 0.01 * 0.05
            header = Header(stamp=Time(sec=int(t), nanosec=int(round(t % 1 * 1e9)) % 1_000_000_000),
                            frame_id='odom')
            pose = msg['geometry_msgs/msg/Pose'](
                position=msg['geometry_msgs/msg/Point'](x=ox, y=oy, z=0.0),
                orientation=msg['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)))
            zero = msg['geometry_msgs/msg/Vector3'](x=0.0, y=0.0, z=0.0)
            odometry = msg['nav_msgs/msg/Odometry'](
                header=header, child_frame_id='base_link',
                pose=msg['geometry_msgs/msg/PoseWithCovariance'](pose=pose, covariance=np.zeros(36)),
                twist=msg['geometry_msgs/msg/TwistWithCovariance'](
                    twist=msg['geometry_msgs/msg/Twist'](linear=zero, angular=zero), covariance=np.zeros(36)))
            writer.write(odom_conn, int(t * 1e9), TYPES.serialize_cdr(odometry, odometry.__msgtype__))
            if step % 20 == 0:
                east, north = utm(1.2 * step * 0.05 + rng.normal(0, 0.5), rng.normal(0, 0.5))
                lon, lat = to_latlon.transform(east, north)
                fix = msg['sensor_msgs/msg/NavSatFix'](
                    header=header, status=msg['sensor_msgs/msg/NavSatStatus'](status=0, service=1),
                    latitude=lat, longitude=lon, altitude=180.0,
                    position_covariance=np.array([0.25, 0, 0, 0, 0.25, 0, 0, 0, 1.0]), position_covariance_type=2)
                writer.write(fix_conn, int(t * 1e9), TYPES.serialize_cdr(fix, fix.__msgtype__))


def run(capsys, *argv: str) -> tuple[int, str, str]:
    parser = argparse.ArgumentParser()
    localise_command.register(parser.add_subparsers())
    args = parser.parse_args(['localise', *argv])
    code = args.func(args)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_an_outdoor_bag_is_localised_on_gps_and_drawn(tmp_path, capsys):
    bag, png = tmp_path / 'walk', tmp_path / 'track.png'
    write_walk_bag(bag)
    code, out, _ = run(capsys, str(bag), '--start', f'utm:{ORIGIN_E},{ORIGIN_N},0', '--json', '--png', str(png))
    assert code == 0
    summary = json.loads(out)
    assert summary['odometry_messages'] == 800 and summary['fixes'] == 40
    assert summary['layers'] == ['utm'] and summary['end']['mode'] == 'gps'
    assert summary['distance_by_mode_m']['gps'] > 35.0
    # Without GPS the yaw drift would leave the end ~9 m north of the truth; with it the end is on the truth.
    assert summary['end']['x'] - ORIGIN_E == pytest.approx(48.0, abs=1.5)
    assert abs(summary['end']['y'] - ORIGIN_N) < 1.5
    assert summary['counters']['gps_accepted'] >= 30 and summary['counters']['gps_rejected'] == 0
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_bad_arguments_fail_with_a_clear_message(tmp_path, capsys):
    code, _, err = run(capsys, str(tmp_path / 'none.mcap'), '--start', 'utm:1,2')
    assert code == 1 and 'no such bag' in err
    code, _, err = run(capsys, str(tmp_path / 'none.mcap'), '--start', 'utm:1')
    assert code == 1 and 'LAYER:X,Y' in err
    config = tmp_path / 'bad.yaml'
    config.write_text('/**:\n  ros__parameters:\n    gps_enter_cnt: 3\n')
    code, _, err = run(capsys, str(tmp_path / 'none.mcap'), '--start', 'utm:1,2', '--config', str(config))
    assert code == 1 and 'unknown key "gps_enter_cnt"' in err
