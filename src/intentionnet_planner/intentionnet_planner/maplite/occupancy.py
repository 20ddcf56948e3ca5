"""Floor plans read with nav2 map_server's semantics, binarised and inflated for planning."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from intentionnet_common.config import ConfigError, load_yaml

DEFAULT_ROBOT_RADIUS_M = 0.35
MAP_MODES = ('trinary', 'scale', 'raw')
MAP_YAML_KEYS = {'image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh', 'mode'}


class MapFileError(ValueError):
    """A map_server YAML or its image is wrong; the message names the file and the key."""


@dataclass
class OccupancyMap:
    """A binarised floor plan; row 0 is the bottom row of the image (row grows with +y, col with +x)."""

    map_id: str
    resolution: float
    origin: tuple[float, float]
    free: np.ndarray
    unknown: np.ndarray
    robot_radius: float = DEFAULT_ROBOT_RADIUS_M
    source: Path | None = None
    planning_free: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.planning_free = inflate_free_space(self.free & ~self.unknown, self.resolution, self.robot_radius)

    def clearance(self) -> np.ndarray:
        """Metres from each cell centre to the nearest blocked or unknown cell (or the grid's border)."""
        return clearance_field(self.free & ~self.unknown, self.resolution)

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the grid."""
        return self.free.shape

    @property
    def width_m(self) -> float:
        """Extent along +x in metres."""
        return self.free.shape[1] * self.resolution

    @property
    def height_m(self) -> float:
        """Extent along +y in metres."""
        return self.free.shape[0] * self.resolution

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding the point (may lie outside the grid)."""
        col = math.floor((x - self.origin[0]) / self.resolution)
        row = math.floor((y - self.origin[1]) / self.resolution)
        return row, col

    def cell_to_world(self, row: int, col: int) -> tuple[float, float]:
        """Centre of a cell in map metres."""
        return (float(self.origin[0] + (col + 0.5) * self.resolution),
                float(self.origin[1] + (row + 0.5) * self.resolution))

    def contains(self, x: float, y: float) -> bool:
        """Whether the point lies on the grid."""
        row, col = self.world_to_cell(x, y)
        return 0 <= row < self.shape[0] and 0 <= col < self.shape[1]

    def is_free(self, x: float, y: float) -> bool:
        """Whether the point is on a free (not occupied, not unknown) cell, before inflation."""
        if not self.contains(x, y):
            return False
        row, col = self.world_to_cell(x, y)
        return bool(self.free[row, col] and not self.unknown[row, col])

    def line_of_sight(self, start: tuple[float, float], end: tuple[float, float]) -> bool:
        """Whether every cell on the segment is free (before inflation): a wall between two points hides one."""
        steps = max(2, int(math.hypot(end[0] - start[0], end[1] - start[1]) / (0.5 * self.resolution)) + 1)
        return all(self.is_free(start[0] + (end[0] - start[0]) * k / (steps - 1),
                                start[1] + (end[1] - start[1]) * k / (steps - 1)) for k in range(steps))

    def nearest_planning_cell(self, x: float, y: float, max_distance_m: float) -> tuple[int, int] | None:
        """The inflated-free cell closest to a point within max_distance_m (Exits sit in doorways)."""
        return nearest_cell(self.planning_free, self.world_to_cell(x, y), max_distance_m / self.resolution)


def nearest_cell(mask: np.ndarray, cell: tuple[int, int], reach: float) -> tuple[int, int] | None:
    """The set cell of a mask closest to a (row, col) cell, which may lie off the grid, within `reach` cells."""
    row, col = cell
    span = math.ceil(reach)
    r0, r1 = max(row - span, 0), min(row + span + 1, mask.shape[0])
    c0, c1 = max(col - span, 0), min(col + span + 1, mask.shape[1])
    if r0 >= r1 or c0 >= c1:
        return None
    rows, cols = np.nonzero(mask[r0:r1, c0:c1])
    if rows.size == 0:
        return None
    dist = np.hypot(rows + r0 - row, cols + c0 - col)
    best = int(np.argmin(dist))
    if dist[best] > reach:
        return None
    return int(rows[best] + r0), int(cols[best] + c0)


def clearance_field(free: np.ndarray, resolution: float) -> np.ndarray:
    """Metres from each cell centre to the edge of the nearest blocked cell; the grid's border counts as a wall."""
    from scipy.ndimage import distance_transform_edt

    padded = np.pad(free, 1, constant_values=False)
    return (distance_transform_edt(padded)[1:-1, 1:-1] - 0.5) * resolution


def inflate_free_space(free: np.ndarray, resolution: float, robot_radius: float) -> np.ndarray:
    """Free cells whose centre is farther than the robot radius from the edge of any blocked cell."""
    if robot_radius <= 0.0:
        return free.copy()
    return free & (clearance_field(free, resolution) > robot_radius + 1e-9)


def read_map_yaml(path: str | Path) -> dict[str, Any]:
    """Read and check a map_server YAML; every error names the file and the key."""
    path = Path(path)
    try:
        meta = load_yaml(path)
    except (ConfigError, OSError) as exc:
        raise MapFileError(f'cannot read map YAML: {exc}') from exc
    problems = [f'{path}: missing key "{key}"' for key in ('image', 'resolution', 'origin') if key not in meta]
    problems += [f'{path}: unknown key "{key}" (known: {", ".join(sorted(MAP_YAML_KEYS))})'
                 for key in meta if key not in MAP_YAML_KEYS]
    if problems:
        raise MapFileError('; '.join(problems))
    meta = {'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.196, 'mode': 'trinary', **meta}
    _check_map_values(path, meta)
    return meta


def _check_map_values(path: Path, meta: dict[str, Any]) -> None:
    """Types and ranges of the map_server keys."""
    res = meta['resolution']
    if isinstance(res, bool) or not isinstance(res, int | float) or res <= 0:
        raise MapFileError(f'{path}: "resolution" must be a positive number of metres per pixel, got {res!r}')
    origin = meta['origin']
    if not (isinstance(origin, list) and len(origin) in (2, 3) and all(isinstance(v, int | float) for v in origin)):
        raise MapFileError(f'{path}: "origin" must be [x, y, yaw], got {origin!r}')
    if len(origin) == 3 and abs(origin[2]) > 1e-9:
        raise MapFileError(f'{path}: "origin" yaw {origin[2]} is not supported (map_server ignores it too); use 0')
    for key in ('occupied_thresh', 'free_thresh'):
        value = meta[key]
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= 1.0:
            raise MapFileError(f'{path}: "{key}" must be a number in [0, 1], got {value!r}')
    if meta['free_thresh'] > meta['occupied_thresh']:
        raise MapFileError(f'{path}: "free_thresh" {meta["free_thresh"]} exceeds "occupied_thresh"')
    if meta['negate'] not in (0, 1, True, False):
        raise MapFileError(f'{path}: "negate" must be 0 or 1, got {meta["negate"]!r}')
    if str(meta['mode']).lower() not in MAP_MODES:
        raise MapFileError(f'{path}: "mode" must be one of {", ".join(MAP_MODES)}, got {meta["mode"]!r}')


def read_image(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Pixels as float RGB (or grey) in [0, 1] and alpha in [0, 1] (None when opaque by format)."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            if image.mode == 'P':
                image = image.convert('RGBA' if 'transparency' in image.info else 'RGB')
            elif image.mode in ('I', 'I;16', 'I;16B', 'F'):
                pixels = np.asarray(image, dtype=np.float64)
                return pixels / max(float(pixels.max()), 1.0), None
            elif image.mode not in ('L', 'LA', 'RGB', 'RGBA'):
                image = image.convert('RGB')
            pixels = np.asarray(image, dtype=np.float64) / 255.0
    except FileNotFoundError as exc:
        raise MapFileError(f'{path}: image file not found') from exc
    except (OSError, UnidentifiedImageError) as exc:
        raise MapFileError(f'{path}: not a readable image ({exc})') from exc
    if pixels.ndim == 3 and pixels.shape[2] in (2, 4):
        return pixels[..., :-1], pixels[..., -1]
    return pixels, None


def classify_pixels(colour: np.ndarray, alpha: np.ndarray | None, meta: dict[str, Any]) -> tuple[np.ndarray, ...]:
    """(free, unknown) per pixel, exactly as nav2 map_server thresholds them; transparent pixels are unknown."""
    mode = str(meta['mode']).lower()
    channels = colour if colour.ndim == 3 else colour[..., None]
    if mode == 'trinary' and alpha is not None:
        channels = np.concatenate([channels, alpha[..., None]], axis=2)  # map_server averages alpha in
    shade = channels.mean(axis=2)
    occ = shade if meta['negate'] else 1.0 - shade
    if mode == 'raw':
        value = np.rint(shade * 255.0)
        unknown = value > 100
        free = ~unknown & (value < meta['free_thresh'] * 100.0)
    else:
        free = occ < meta['free_thresh']
        unknown = ~free & (occ <= meta['occupied_thresh'])
    if alpha is not None:
        transparent = alpha < 1.0 if mode == 'scale' else alpha == 0.0
        unknown |= transparent
        free &= ~transparent
    return free, unknown


def load_map_yaml(path: str | Path, robot_radius: float = DEFAULT_ROBOT_RADIUS_M,
                  map_id: str | None = None) -> OccupancyMap:
    """Load a map_server YAML + image into an OccupancyMap (image rows flipped so row 0 is the bottom)."""
    path = Path(path)
    meta = read_map_yaml(path)
    image_path = Path(meta['image'])
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    colour, alpha = read_image(image_path)
    free, unknown = classify_pixels(colour, alpha, meta)
    return OccupancyMap(
        map_id=map_id or path.stem,
        resolution=float(meta['resolution']),
        origin=(float(meta['origin'][0]), float(meta['origin'][1])),
        free=np.ascontiguousarray(free[::-1]),
        unknown=np.ascontiguousarray(unknown[::-1]),
        robot_radius=robot_radius,
        source=path,
    )


def write_map_yaml(out_dir: str | Path, name: str, free: np.ndarray, resolution: float,
                   origin: tuple[float, float] = (0.0, 0.0), unknown: np.ndarray | None = None) -> Path:
    """Write a map_server YAML + PGM (254 free, 0 occupied, 205 unknown) atomically; free has row 0 at the bottom."""
    import os
    import tempfile

    from PIL import Image

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    pixels = np.where(free, 254, 0).astype(np.uint8)
    if unknown is not None:
        pixels[unknown] = 205
    meta = {'image': f'{name}.pgm', 'resolution': float(resolution),
            'origin': [float(origin[0]), float(origin[1]), 0.0],
            'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.196, 'mode': 'trinary'}
    with tempfile.TemporaryDirectory(dir=out_dir, prefix=f'.{name}.') as tmp:
        Image.fromarray(pixels[::-1]).save(Path(tmp) / f'{name}.pgm')
        (Path(tmp) / f'{name}.yaml').write_text(yaml.safe_dump(meta, sort_keys=False))
        os.replace(Path(tmp) / f'{name}.pgm', out_dir / f'{name}.pgm')
        os.replace(Path(tmp) / f'{name}.yaml', out_dir / f'{name}.yaml')
    return out_dir / f'{name}.yaml'
