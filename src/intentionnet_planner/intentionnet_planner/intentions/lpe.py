"""LPE intentions (paper section 3.2): a robot-centred, heading-up map crop with past (red) and planned (blue) paths."""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from intentionnet_common.geometry import Pose2D

FREE_RGB = (255, 255, 255)
OCCUPIED_RGB = (0, 0, 0)
UNKNOWN_RGB = (128, 128, 128)
PAST_RGB = (255, 0, 0)
PLANNED_RGB = (0, 0, 255)
LINE_WIDTH_M = 0.35  # paths are drawn about a robot radius wide, at least 1 px


class GridLike(Protocol):
    """What the renderer needs of an OccupancyMap."""

    resolution: float
    origin: tuple[float, float]
    free: np.ndarray
    unknown: np.ndarray


def world_to_pixels(pose: Pose2D, xy: np.ndarray, size_px: int, width_m: float) -> np.ndarray:
    """Image (u right, v down) coordinates of world points, robot at the centre facing up."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    dx, dy = xy[:, 0] - pose.x, xy[:, 1] - pose.y
    forward, left = c * dx + s * dy, -s * dx + c * dy
    scale = size_px / width_m
    return np.stack([size_px / 2.0 - left * scale, size_px / 2.0 - forward * scale], axis=1)


def pixel_centres_in_world(pose: Pose2D, size_px: int, width_m: float) -> tuple[np.ndarray, np.ndarray]:
    """World x, y of every pixel centre (size_px x size_px arrays)."""
    scale = width_m / size_px
    offsets = (size_px / 2.0 - (np.arange(size_px) + 0.5)) * scale
    forward = offsets[:, None]          # rows: top of the image is ahead
    left = offsets[None, :]             # columns: left of the image is the robot's left
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return pose.x + c * forward - s * left, pose.y + s * forward + c * left


def occupancy_background(grid: GridLike | None, pose: Pose2D, size_px: int, width_m: float) -> np.ndarray:
    """The map around the robot: free white, occupied black, unknown or off the map grey (a GpsBackground draws
    itself)."""
    if grid is not None and hasattr(grid, 'background'):
        return grid.background(pose, size_px, width_m)
    image = np.empty((size_px, size_px, 3), dtype=np.uint8)
    image[:] = UNKNOWN_RGB
    if grid is None:
        return image
    x, y = pixel_centres_in_world(pose, size_px, width_m)
    cols = np.floor((x - grid.origin[0]) / grid.resolution).astype(np.int64)
    rows = np.floor((y - grid.origin[1]) / grid.resolution).astype(np.int64)
    inside = (rows >= 0) & (rows < grid.free.shape[0]) & (cols >= 0) & (cols < grid.free.shape[1])
    r, c = rows[inside], cols[inside]
    known = ~grid.unknown[r, c]
    colours = np.where(grid.free[r, c][:, None], FREE_RGB, OCCUPIED_RGB).astype(np.uint8)
    patch = image[inside]
    patch[known] = colours[known]
    image[inside] = patch
    return image


class GpsBackground:
    """The GPS layer seen from above: buildings occupied, walkways free (a few metres wide), the rest unknown."""

    def __init__(self, buildings, walkways, walkway_width_m: float = 3.0):
        import shapely

        self.buildings = list(buildings)
        self.walkways = list(walkways)
        self.walkway_width_m = walkway_width_m
        self._building_index = shapely.STRtree(self.buildings)
        self._walkway_index = shapely.STRtree(self.walkways)

    def background(self, pose: Pose2D, size_px: int, width_m: float) -> np.ndarray:
        """The crop around the robot, heading up."""
        import cv2
        import shapely

        image = np.empty((size_px, size_px, 3), dtype=np.uint8)
        image[:] = UNKNOWN_RGB
        reach = width_m * math.sqrt(0.5)
        box = shapely.box(pose.x - reach, pose.y - reach, pose.x + reach, pose.y + reach)
        thickness = max(1, round(self.walkway_width_m * size_px / width_m))
        for index in self._walkway_index.query(box):
            pixels = world_to_pixels(pose, np.asarray(self.walkways[index].coords), size_px, width_m)
            cv2.polylines(image, [np.round(pixels - 0.5).astype(np.int32).reshape(-1, 1, 2)], False, FREE_RGB,
                          thickness, cv2.LINE_8)
        nearby = [self.buildings[i] for i in self._building_index.query(box)]
        if nearby:
            x, y = pixel_centres_in_world(pose, size_px, width_m)
            inside = shapely.contains_xy(shapely.union_all(nearby), x, y)
            image[inside] = OCCUPIED_RGB
        return image


def draw_path(image: np.ndarray, pose: Pose2D, xy: np.ndarray, colour: tuple[int, int, int], width_m: float) -> None:
    """Draw a world polyline onto the LPE image in place (anti-aliased, sub-pixel)."""
    import cv2

    if xy is None or len(xy) < 2:
        return
    size_px = image.shape[0]
    shift = 4
    pixels = np.round(world_to_pixels(pose, xy, size_px, width_m) * (1 << shift) - (1 << (shift - 1)))
    thickness = max(1, round(LINE_WIDTH_M * size_px / width_m))
    cv2.polylines(image, [pixels.astype(np.int32).reshape(-1, 1, 2)], False, colour, thickness, cv2.LINE_AA, shift)


def render_lpe(grid: GridLike | None, pose: Pose2D, past_xy: np.ndarray | None, planned_xy: np.ndarray | None,
               size_px: int = 112, width_m: float = 20.0) -> np.ndarray:
    """The LPE image (size_px x size_px x 3 uint8 RGB) on an OccupancyMap, a GpsBackground or None (grey)."""
    if size_px < 8 or width_m <= 0:
        raise ValueError(f'LPE size must be >= 8 px and width > 0 m, got {size_px} px, {width_m} m')
    image = occupancy_background(grid, pose, size_px, width_m)
    draw_path(image, pose, past_xy, PAST_RGB, width_m)
    draw_path(image, pose, planned_xy, PLANNED_RGB, width_m)
    return image
