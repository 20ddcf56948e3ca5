"""Image conversions shared by the dataset builder, the policy and the node (numpy and OpenCV only)."""

from __future__ import annotations

import cv2
import numpy as np

CHANNEL_ORDER = {'rgb8': (0, 1, 2), 'bgr8': (2, 1, 0), 'rgba8': (0, 1, 2), 'bgra8': (2, 1, 0)}


def rgb_from_fields(encoding: str, height: int, width: int, step: int, data) -> np.ndarray:
    """An HxWx3 uint8 RGB array from the fields of a sensor_msgs/Image (rclpy or rosbags message)."""
    if encoding not in CHANNEL_ORDER:
        raise ValueError(f'unsupported image encoding {encoding!r} (expected one of {", ".join(CHANNEL_ORDER)})')
    channels = 4 if encoding.endswith('a8') else 3
    buffer = np.frombuffer(data, dtype=np.uint8)
    if buffer.size < height * step or step < width * channels:
        raise ValueError(f'image data of {buffer.size} bytes does not fit {width}x{height} {encoding} '
                         f'with step {step}')
    pixels = buffer[:height * step].reshape(height, step)[:, :width * channels].reshape(height, width, channels)
    return pixels[:, :, list(CHANNEL_ORDER[encoding])]


def resize_rgb(image: np.ndarray, size: int) -> np.ndarray:
    """Resize to size x size with area averaging (the same at dataset build and run time)."""
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f'expected an HxWx3 RGB image, got shape {image.shape}')
    if image.shape[0] == size and image.shape[1] == size:
        return np.ascontiguousarray(image, dtype=np.uint8)
    shrinking = image.shape[0] >= size and image.shape[1] >= size
    return cv2.resize(np.ascontiguousarray(image), (size, size),
                      interpolation=cv2.INTER_AREA if shrinking else cv2.INTER_LINEAR)
