"""Synthetic bags with the recording schema (three cameras, cmd_vel, intention/dlm, odom), for tests and benchmarks.

The scene is learnable on purpose: a bright vertical bar whose position encodes the commanded
angular velocity, so a controller can be checked to fit it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

INTENTION_PLAN = (('forward', 4.0), ('left', 2.0), ('forward', 2.0), ('right', 2.0))


def scene(angular: float, camera: int, size: int, tint: int) -> np.ndarray:
    """An RGB frame with a bar offset by the angular command (mirrored per camera)."""
    image = np.full((size, size, 3), 40 + tint, dtype=np.uint8)
    column = int((0.5 + 0.35 * angular) * (size - 4)) + (camera - 1) * size // 8
    column = int(np.clip(column, 0, size - 4))
    image[:, column:column + 4] = (230, 200, 60)
    return image


def command_at(t: float) -> tuple[str, float, float]:
    """The intention and expert command of the scripted drive at time t."""
    cycle = sum(d for _w, d in INTENTION_PLAN)
    t_in, start = t % cycle, 0.0
    for word, duration in INTENTION_PLAN:
        if t_in < start + duration:
            phase = (t_in - start) / duration
            angular = {'left': 0.8, 'right': -0.8}.get(word, 0.2 * np.sin(2 * np.pi * phase))
            return word, 0.6 if word == 'forward' else 0.3, float(angular * np.sin(np.pi * phase) if word != 'forward'
                                                                   else angular)
        start += duration
    raise AssertionError('unreachable')


def write_bag(path: str | Path, seconds: float = 10.0, rate_hz: float = 15.0, size: int = 32,
              storage: str = 'mcap', gap_at_s: float | None = None, skip_topics: tuple[str, ...] = (),
              lpe: bool = False, stop_last_s: float = 0.0) -> Path:
    """Write a ROS 2 bag (rosbags Writer) of a scripted drive; gap_at_s drops one second of all topics, and the
    last stop_last_s seconds say `stop` and stand still, as at a goal."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    image_t, twist_t, string_t = (store.types[n] for n in
                                  ('sensor_msgs/msg/Image', 'geometry_msgs/msg/Twist', 'std_msgs/msg/String'))
    header_t, time_t, vec_t = (store.types[n] for n in
                               ('std_msgs/msg/Header', 'builtin_interfaces/msg/Time', 'geometry_msgs/msg/Vector3'))
    plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
    path = Path(path)
    topics = {'left': '/camera/left/image_raw', 'center': '/camera/center/image_raw',
              'right': '/camera/right/image_raw'}
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conns = {name: writer.add_connection(topic, image_t.__msgtype__, typestore=store)
                 for name, topic in topics.items() if topic not in skip_topics}
        cmd = writer.add_connection('/cmd_vel', twist_t.__msgtype__, typestore=store)
        dlm = writer.add_connection('/intention/dlm', string_t.__msgtype__, typestore=store)
        lpe_conn = writer.add_connection('/intention/lpe', image_t.__msgtype__, typestore=store) if lpe else None

        def image_msg(pixels: np.ndarray, stamp_ns: int):
            header = header_t(stamp=time_t(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id='camera')
            return image_t(header=header, height=pixels.shape[0], width=pixels.shape[1], encoding='rgb8',
                           is_bigendian=0, step=pixels.shape[1] * 3, data=pixels.reshape(-1))

        for i in range(int(seconds * rate_hz)):
            t = i / rate_hz
            if gap_at_s is not None and gap_at_s <= t < gap_at_s + 1.0:
                continue
            stamp = 10**9 + int(t * 1e9)
            word, linear, angular = command_at(t) if t < seconds - stop_last_s else ('stop', 0.0, 0.0)
            writer.write(dlm, stamp, store.serialize_cdr(string_t(data=word), string_t.__msgtype__))
            for camera, name in enumerate(('left', 'center', 'right')):
                if name in conns:
                    msg = image_msg(scene(angular, camera, size, tint=i % 7), stamp + camera * 1_000_000)
                    writer.write(conns[name], stamp + camera * 1_000_000, store.serialize_cdr(msg, image_t.__msgtype__))
            if lpe_conn is not None:
                msg = image_msg(scene(angular, 1, size, tint=100), stamp)
                writer.write(lpe_conn, stamp + 500_000, store.serialize_cdr(msg, image_t.__msgtype__))
            twist = twist_t(linear=vec_t(x=linear, y=0.0, z=0.0), angular=vec_t(x=0.0, y=0.0, z=angular))
            writer.write(cmd, stamp + 10_000_000, store.serialize_cdr(twist, twist_t.__msgtype__))
    return path
