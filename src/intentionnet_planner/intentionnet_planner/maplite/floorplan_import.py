"""Turn a visitor floor-plan picture into a map_server map: white corridors free, colour, lines and text occupied."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from intentionnet_planner.maplite.occupancy import MapFileError, read_image, write_map_yaml


@dataclass(frozen=True)
class ScalePoints:
    """Two image pixels (x right, y down) a known distance apart in the real building."""

    x1: float
    y1: float
    x2: float
    y2: float
    metres: float

    @classmethod
    def parse(cls, text: str) -> ScalePoints:
        """X1,Y1,X2,Y2,METRES."""
        try:
            values = [float(v) for v in text.split(',')]
        except ValueError:
            values = []
        if len(values) != 5:
            raise ValueError(f'--scale-points "{text}": expected X1,Y1,X2,Y2,METRES (pixels, pixels, metres)')
        points = cls(*values)
        if points.pixels <= 0 or points.metres <= 0:
            raise ValueError(f'--scale-points "{text}": the two points must differ and METRES must be positive')
        return points

    @property
    def pixels(self) -> float:
        return math.hypot(self.x2 - self.x1, self.y2 - self.y1)

    @property
    def resolution(self) -> float:
        """Metres per pixel."""
        return self.metres / self.pixels


def binarise_floor_plan(image_path: Path, threshold: float = 0.9, min_free_area_m2: float = 1.0,
                        resolution: float = 0.1, outside_unknown: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(free, unknown) with row 0 at the bottom: a pixel is free when all its colour channels exceed threshold."""
    from skimage.morphology import remove_small_objects
    from skimage.segmentation import clear_border

    if not 0.0 < threshold < 1.0:
        raise ValueError(f'threshold must lie in (0, 1), got {threshold}')
    colour, alpha = read_image(image_path)
    channels = colour if colour.ndim == 3 else colour[..., None]
    free = channels.min(axis=2) >= threshold
    unknown = np.zeros_like(free) if alpha is None else alpha < 0.5
    free &= ~unknown
    min_pixels = max(int(min_free_area_m2 / resolution**2), 1)
    free = remove_small_objects(free, max_size=min_pixels, connectivity=1) if min_pixels > 1 else free
    if outside_unknown:
        inside = clear_border(free)
        unknown |= free & ~inside
        free = inside
    return free[::-1].copy(), unknown[::-1].copy()


def import_floor_plan(image_path: str | Path, scale: ScalePoints, out_dir: str | Path, name: str | None = None,
                      threshold: float = 0.9, min_free_area_m2: float = 1.0, outside_unknown: bool = False) -> Path:
    """Binarise a floor-plan picture and write NAME.yaml + NAME.pgm (atomically) into out_dir; the YAML path."""
    image_path = Path(image_path)
    if not image_path.is_file():
        raise MapFileError(f'{image_path}: image file not found')
    free, unknown = binarise_floor_plan(image_path, threshold, min_free_area_m2, scale.resolution, outside_unknown)
    if not free.any():
        raise MapFileError(f'{image_path}: no pixel is lighter than threshold {threshold}: nothing would be free')
    return write_map_yaml(out_dir, name or image_path.stem, free, scale.resolution, unknown=unknown)
