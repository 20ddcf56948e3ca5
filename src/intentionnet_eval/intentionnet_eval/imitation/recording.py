"""Episodes recorded as MCAP bags in the schema of real teleoperation, so one converter reads both.

Topics (absolute, as a recorder in the root namespace writes them): camera/{left,center,right}/image_raw
(sensor_msgs/Image rgb8), cmd_vel (geometry_msgs/Twist: the expert's label, written just after the
frame it answers), intention/dlm (std_msgs/String), odom (nav_msgs/Odometry, drifting), and
optionally intention/lpe (sensor_msgs/Image). The bag is written under a hidden name and renamed
when closed (from DIR/.partial/), so a crash never leaves a half bag that looks whole.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

import numpy as np

from intentionnet_common.geometry import Pose2D, quaternion_from_yaw

CAMERA_TOPICS = ('/camera/left/image_raw', '/camera/center/image_raw', '/camera/right/image_raw')
CAMERA_FRAMES = ('camera_left', 'camera_center', 'camera_right')
LABEL_DELAY_NS = 1_000_000          # cmd_vel follows its frame by 1 ms: "the command just after the frame"
EPOCH_NS = 1_700_000_000 * 10**9    # recordings start at a plausible wall-clock time, not 1970


class EpisodeRecorder:
    """Writes one episode's frames, intentions, labels and odometry into an MCAP bag."""

    def __init__(self, path: Path, record_lpe: bool = False, start_ns: int = EPOCH_NS,
                 custom_data: dict[str, str] | None = None):
        from intentionnet_bringup.bag_writer import RawBagWriter

        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'{self.path}: an episode is already recorded there')
        self._partial = self.path.parent / '.partial' / self.path.name
        if self._partial.exists():
            shutil.rmtree(self._partial)
        self._partial.parent.mkdir(parents=True, exist_ok=True)
        self._writer = RawBagWriter(self._partial, custom_data)
        self._types = self._writer.typestore.types
        self._serialize = self._writer.typestore.serialize_cdr
        self.record_lpe = record_lpe
        self.start_ns = start_ns
        self.frames = 0

    def _stamp(self, time_ns: int):
        """builtin_interfaces/Time of a bag time."""
        return self._types['builtin_interfaces/msg/Time'](sec=time_ns // 10**9, nanosec=time_ns % 10**9)

    def _header(self, time_ns: int, frame_id: str):
        """std_msgs/Header."""
        return self._types['std_msgs/msg/Header'](stamp=self._stamp(time_ns), frame_id=frame_id)

    def _write(self, topic: str, type_name: str, time_ns: int, message) -> None:
        """Serialise and write one message."""
        self._writer.write(topic, type_name, time_ns, bytes(self._serialize(message, type_name)))

    def _image(self, time_ns: int, frame_id: str, pixels: np.ndarray):
        """sensor_msgs/Image rgb8 of an HxWx3 uint8 array."""
        pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
        height, width = pixels.shape[:2]
        return self._types['sensor_msgs/msg/Image'](
            header=self._header(time_ns, frame_id), height=height, width=width, encoding='rgb8',
            is_bigendian=0, step=width * 3, data=pixels.reshape(-1))

    def _odometry(self, time_ns: int, pose: Pose2D, velocity: tuple[float, float]):
        """nav_msgs/Odometry, odom -> base_link, planar."""
        t = self._types
        qx, qy, qz, qw = quaternion_from_yaw(pose.yaw)
        vec = t['geometry_msgs/msg/Vector3']
        return t['nav_msgs/msg/Odometry'](
            header=self._header(time_ns, 'odom'), child_frame_id='base_link',
            pose=t['geometry_msgs/msg/PoseWithCovariance'](
                pose=t['geometry_msgs/msg/Pose'](position=t['geometry_msgs/msg/Point'](x=pose.x, y=pose.y, z=0.0),
                                                 orientation=t['geometry_msgs/msg/Quaternion'](x=qx, y=qy, z=qz, w=qw)),
                covariance=np.zeros(36)),
            twist=t['geometry_msgs/msg/TwistWithCovariance'](
                twist=t['geometry_msgs/msg/Twist'](linear=vec(x=float(velocity[0]), y=0.0, z=0.0),
                                                   angular=vec(x=0.0, y=0.0, z=float(velocity[1]))),
                covariance=np.zeros(36)))

    def write_step(self, time_s: float, images, intention: str, label: tuple[float, float],
                   odom_pose: Pose2D, odom_velocity: tuple[float, float], lpe: np.ndarray | None = None) -> None:
        """One control step: frames and intention at time_s, the label 1 ms later."""
        t = self._types
        time_ns = self.start_ns + round(time_s * 1e9)
        for topic, frame, pixels in zip(CAMERA_TOPICS, CAMERA_FRAMES, images, strict=True):
            self._write(topic, 'sensor_msgs/msg/Image', time_ns, self._image(time_ns, frame, pixels))
        self._write('/intention/dlm', 'std_msgs/msg/String', time_ns, t['std_msgs/msg/String'](data=intention))
        if self.record_lpe and lpe is not None:
            self._write('/intention/lpe', 'sensor_msgs/msg/Image', time_ns, self._image(time_ns, 'base_link', lpe))
        self._write('/odom', 'nav_msgs/msg/Odometry', time_ns, self._odometry(time_ns, odom_pose, odom_velocity))
        vec = t['geometry_msgs/msg/Vector3']
        twist = t['geometry_msgs/msg/Twist'](linear=vec(x=float(label[0]), y=0.0, z=0.0),
                                             angular=vec(x=0.0, y=0.0, z=float(label[1])))
        self._write('/cmd_vel', 'geometry_msgs/msg/Twist', time_ns + LABEL_DELAY_NS, twist)
        self.frames += 1

    def close(self) -> Path:
        """Finish the bag and move it to its final name."""
        self._writer.close()
        os.replace(self._partial, self.path)
        with contextlib.suppress(OSError):
            self._partial.parent.rmdir()   # only once no other worker is still writing there
        return self.path

    def abort(self) -> None:
        """Drop a partly written episode."""
        try:
            self._writer.close()
        finally:
            shutil.rmtree(self._partial, ignore_errors=True)
