"""The three RealSense colour streams (left, center, right) by serial number; pyrealsense2 is imported lazily."""

from __future__ import annotations

import time

import numpy as np


class CameraError(RuntimeError):
    """A camera cannot be opened or has stopped delivering frames."""


class RealSenseCameras:
    """Opens one pipeline per serial number and hands out the newest RGB frame of each."""

    def __init__(self, serials: list[str], width: int = 640, height: int = 480, fps: int = 30):
        if len(serials) != 3 or not all(serials):
            raise CameraError(f'camera_serials must list three serial numbers (left, center, right), got {serials}')
        try:
            import pyrealsense2 as rs
        except ImportError as exc:
            raise CameraError('pyrealsense2 is not installed (pip install pyrealsense2), or set camera_source: '
                              'topics to take the images from running camera drivers') from exc
        self._pipelines = []
        for serial in serials:
            config = rs.config()
            config.enable_device(serial)
            config.enable_stream(rs.stream.color, width, height, rs.format.rgb8, fps)
            pipeline = rs.pipeline()
            try:
                pipeline.start(config)
            except RuntimeError as exc:
                self.close()
                raise CameraError(f'RealSense {serial}: cannot start the colour stream: {exc}') from exc
            self._pipelines.append(pipeline)
        self.latest: list[np.ndarray | None] = [None, None, None]
        self.stamps: list[float | None] = [None, None, None]

    def poll(self) -> None:
        """Take whatever new frames have arrived, without blocking."""
        for index, pipeline in enumerate(self._pipelines):
            frames = pipeline.poll_for_frames()
            if frames:
                colour = frames.get_color_frame()
                if colour:
                    self.latest[index] = np.asanyarray(colour.get_data()).copy()
                    self.stamps[index] = time.monotonic()

    def close(self) -> None:
        """Stop every pipeline that started."""
        for pipeline in self._pipelines:
            pipeline.stop()
        self._pipelines = []
