"""Static obstacles and moving pedestrians: parsed from a scenario YAML or added through the API."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from intentionnet_common.config import ConfigError, load_yaml
from intentionnet_common.geometry import Pose2D

# Footprint (length, width) and height of each kind of obstacle, when the scenario gives no size.
KIND_SIZES = {
    'box': (0.6, 0.6, 0.6), 'bin': (0.5, 0.5, 0.9), 'table': (1.4, 0.8, 0.75), 'chair': (0.5, 0.5, 0.9),
    'shelf': (1.2, 0.4, 1.8), 'pedestrian': (0.5, 0.5, 1.75)}
ROUND_KINDS = {'bin', 'pedestrian'}


@dataclass
class Obstacle:
    """A body on one layer: static furniture, or a pedestrian that walks a path."""

    name: str
    kind: str
    layer: str
    pose: Pose2D
    size: tuple[float, float, float]
    colour: tuple[float, float, float] = (0.5, 0.5, 0.5)
    path: np.ndarray | None = None  # pedestrians: waypoints (N x 2) in the layer frame
    speed: float = 1.2
    loop: bool = False
    travelled: float = field(default=0.0, repr=False)

    @property
    def round(self) -> bool:
        """Round things collide as a disc of the footprint's width."""
        return self.kind in ROUND_KINDS

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which layer-frame points (N x 2) lie inside the obstacle's footprint."""
        dx, dy = points[:, 0] - self.pose.x, points[:, 1] - self.pose.y
        if self.round:
            return dx * dx + dy * dy <= (self.size[1] / 2) ** 2
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        along, across = c * dx + s * dy, -s * dx + c * dy
        return (np.abs(along) <= self.size[0] / 2) & (np.abs(across) <= self.size[1] / 2)

    def advance(self, dt: float) -> None:
        """Walk dt seconds along the path (loop: back to the start; otherwise turn round at the ends)."""
        if self.path is None or len(self.path) < 2:
            return
        self.travelled += self.speed * dt
        self.pose = pose_along(self.path, self.travelled, self.loop)


def pose_along(path: np.ndarray, distance: float, loop: bool) -> Pose2D:
    """Position and heading after walking `distance` along a polyline (closed when loop)."""
    points = np.vstack([path, path[:1]]) if loop else np.vstack([path, path[-2::-1]])
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = float(lengths.sum())
    if total <= 0.0:
        return Pose2D(float(path[0, 0]), float(path[0, 1]), 0.0)
    s = distance % total
    index = min(int(np.searchsorted(np.cumsum(lengths), s, side='right')), len(lengths) - 1)
    start = float(np.cumsum(lengths)[index - 1]) if index else 0.0
    fraction = (s - start) / lengths[index] if lengths[index] > 0 else 0.0
    a, b = points[index], points[index + 1]
    xy = a + fraction * (b - a)
    return Pose2D(float(xy[0]), float(xy[1]), math.atan2(b[1] - a[1], b[0] - a[0]))


def _number_list(item: dict, key: str, length: int, where: str) -> list[float]:
    """A list of `length` numbers from a scenario entry, or a ConfigError naming it."""
    value = item.get(key)
    if not (isinstance(value, list) and len(value) == length and all(isinstance(v, (int, float)) for v in value)):
        raise ConfigError(f'{where}: "{key}" must be a list of {length} numbers, got {value!r}')
    return [float(v) for v in value]


def obstacle_from_dict(item: dict[str, Any], default_layer: str, where: str, name: str) -> Obstacle:
    """One obstacle or pedestrian entry of a scenario file."""
    known = {'name', 'kind', 'layer', 'position', 'yaw', 'size', 'colour', 'path', 'speed', 'loop'}
    unknown = set(item) - known
    if unknown:
        raise ConfigError(f'{where}: unknown keys {sorted(unknown)} (known: {sorted(known)})')
    kind = item.get('kind', 'pedestrian' if 'path' in item else 'box')
    if kind not in KIND_SIZES:
        raise ConfigError(f'{where}: kind "{kind}" is not one of {sorted(KIND_SIZES)}')
    path = None
    if 'path' in item:
        path = np.array([_number_list({'p': p}, 'p', 2, f'{where}.path') for p in item['path']])
        if len(path) < 2:
            raise ConfigError(f'{where}: "path" needs at least two waypoints')
        position = path[0]
    else:
        position = _number_list(item, 'position', 2, where)
    size = tuple(_number_list(item, 'size', 3, where)) if 'size' in item else KIND_SIZES[kind]
    colour = tuple(_number_list(item, 'colour', 3, where)) if 'colour' in item else (0.5, 0.5, 0.5)
    return Obstacle(name=str(item.get('name', name)), kind=kind, layer=str(item.get('layer', default_layer)),
                    pose=Pose2D(float(position[0]), float(position[1]), float(item.get('yaw', 0.0))),
                    size=size, colour=colour, path=path, speed=float(item.get('speed', 1.2)),
                    loop=bool(item.get('loop', False)))


def load_scenario(source: str | Path | dict[str, Any] | None, default_layer: str) -> list[Obstacle]:
    """Obstacles and pedestrians of a scenario (a YAML path or an already-read mapping)."""
    if source is None:
        return []
    data = source if isinstance(source, dict) else load_yaml(source)
    label = '<scenario>' if isinstance(source, dict) else str(source)
    unknown = set(data) - {'obstacles', 'pedestrians'}
    if unknown:
        raise ConfigError(f'{label}: unknown keys {sorted(unknown)} (known: obstacles, pedestrians)')
    result = []
    for key in ('obstacles', 'pedestrians'):
        entries = data.get(key) or []
        if not isinstance(entries, list):
            raise ConfigError(f'{label}: "{key}" must be a list')
        for index, item in enumerate(entries):
            where = f'{label}: {key}[{index}]'
            if not isinstance(item, dict):
                raise ConfigError(f'{where}: expected a mapping')
            if key == 'pedestrians':
                item = {'kind': 'pedestrian', **item}
            result.append(obstacle_from_dict(item, default_layer, where, f'{key[:-1]}_{index}'))
    names = [o.name for o in result]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ConfigError(f'{label}: duplicate names {duplicates}')
    return result
