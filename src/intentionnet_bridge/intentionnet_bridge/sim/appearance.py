"""Procedural textures and colours: each world and region looks different, so no controller overfits one look."""

from __future__ import annotations

import colorsys
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

TEXTURE_PX = 128


@dataclass(frozen=True)
class Texture:
    """An RGB image and the size in metres one repeat of it covers."""

    name: str
    image: np.ndarray
    metres: float


def _colour(rng: np.random.Generator, hue: tuple[float, float], sat: tuple[float, float],
            val: tuple[float, float]) -> np.ndarray:
    """A random colour from HSV ranges, as floats in [0, 1]."""
    rgb = colorsys.hsv_to_rgb(rng.uniform(*hue) % 1.0, rng.uniform(*sat), rng.uniform(*val))
    return np.array(rgb)


def _noise(rng: np.random.Generator, size: int, scale: int) -> np.ndarray:
    """Smooth value noise in [-1, 1]: a coarse random grid upsampled bilinearly (tileable)."""
    coarse = rng.uniform(-1.0, 1.0, (scale, scale))
    coords = np.arange(size) * scale / size
    i0 = np.floor(coords).astype(int)
    frac = coords - i0
    i1 = (i0 + 1) % scale
    rows = coarse[i0] * (1 - frac)[:, None] + coarse[i1] * frac[:, None]
    return rows[:, i0] * (1 - frac)[None, :] + rows[:, i1] * frac[None, :]


def _finish(base: np.ndarray, shade: np.ndarray) -> np.ndarray:
    """Apply a per-pixel brightness field to a colour image and convert to uint8."""
    return (np.clip(base * shade[..., None], 0.0, 1.0) * 255).astype(np.uint8)


def _plaster(rng: np.random.Generator, n: int) -> np.ndarray:
    """Painted plaster: one colour, soft blotches and grain."""
    colour = _colour(rng, (0.0, 1.0), (0.05, 0.45), (0.55, 0.95))
    shade = 1.0 + 0.06 * _noise(rng, n, 8) + 0.04 * rng.uniform(-1, 1, (n, n))
    return _finish(np.broadcast_to(colour, (n, n, 3)), shade)


def _brick(rng: np.random.Generator, n: int) -> np.ndarray:
    """Bricks in running bond with mortar joints and per-brick tone."""
    colour = _colour(rng, (0.0, 0.1), (0.35, 0.75), (0.35, 0.75))
    mortar = _colour(rng, (0.0, 1.0), (0.0, 0.1), (0.6, 0.85))
    rows, cols = 8, 4
    y, x = np.mgrid[0:n, 0:n]
    row = y * rows // n
    shifted = (x + (row % 2) * (n // cols // 2)) % n
    brick_id = row * cols + shifted * cols // n
    tone = rng.uniform(0.8, 1.15, rows * cols)[brick_id]
    joint = ((y % (n // rows)) < 2) | ((shifted % (n // cols)) < 2)
    image = np.where(joint[..., None], mortar, colour * tone[..., None])
    return _finish(image, 1.0 + 0.05 * rng.uniform(-1, 1, (n, n)))


def _panels(rng: np.random.Generator, n: int) -> np.ndarray:
    """Vertical panels with dark seams and a skirting band."""
    colour = _colour(rng, (0.0, 1.0), (0.1, 0.6), (0.4, 0.9))
    x = np.arange(n)
    seams = (x % (n // 4)) < 3
    shade = np.ones((n, n)) - 0.35 * seams[None, :]
    shade[: n // 10] *= 0.55
    return _finish(np.broadcast_to(colour, (n, n, 3)), shade + 0.05 * _noise(rng, n, 4))


def _tiles(rng: np.random.Generator, n: int) -> np.ndarray:
    """Square floor tiles with grout, optionally a checker of two colours."""
    first = _colour(rng, (0.0, 1.0), (0.0, 0.4), (0.45, 0.95))
    second = first if rng.random() < 0.5 else _colour(rng, (0.0, 1.0), (0.0, 0.4), (0.2, 0.9))
    y, x = np.mgrid[0:n, 0:n]
    cells = 4
    checker = ((y * cells // n + x * cells // n) % 2)[..., None]
    image = np.where(checker == 1, first, second)
    grout = ((y % (n // cells)) < 2) | ((x % (n // cells)) < 2)
    image = np.where(grout[..., None], first * 0.6, image)
    return _finish(image, 1.0 + 0.05 * rng.uniform(-1, 1, (n, n)))


def _planks(rng: np.random.Generator, n: int) -> np.ndarray:
    """Wooden planks with grain along x."""
    colour = _colour(rng, (0.05, 0.12), (0.4, 0.8), (0.3, 0.8))
    y, x = np.mgrid[0:n, 0:n]
    plank = y * 6 // n
    tone = rng.uniform(0.8, 1.15, 6)[plank]
    grain = 0.08 * np.sin(x * 0.3 + 6 * _noise(rng, n, 4))
    seam = (y % (n // 6)) < 2
    return _finish(np.broadcast_to(colour, (n, n, 3)), (tone + grain) * np.where(seam, 0.6, 1.0))


def _carpet(rng: np.random.Generator, n: int) -> np.ndarray:
    """Carpet: a saturated colour with strong fine noise."""
    colour = _colour(rng, (0.0, 1.0), (0.2, 0.7), (0.25, 0.7))
    return _finish(np.broadcast_to(colour, (n, n, 3)), 1.0 + 0.15 * rng.uniform(-1, 1, (n, n))
                   + 0.08 * _noise(rng, n, 16))


def _concrete(rng: np.random.Generator, n: int) -> np.ndarray:
    """Grey concrete with stains and slab joints."""
    colour = _colour(rng, (0.0, 1.0), (0.0, 0.08), (0.45, 0.75))
    shade = 1.0 + 0.12 * _noise(rng, n, 6) + 0.06 * rng.uniform(-1, 1, (n, n))
    shade[:2] *= 0.6
    shade[:, :2] *= 0.6
    return _finish(np.broadcast_to(colour, (n, n, 3)), shade)


def _grass(rng: np.random.Generator, n: int) -> np.ndarray:
    """Grass: green with patchy brightness and blade noise."""
    colour = _colour(rng, (0.22, 0.33), (0.45, 0.8), (0.3, 0.6))
    return _finish(np.broadcast_to(colour, (n, n, 3)), 1.0 + 0.2 * _noise(rng, n, 8)
                   + 0.15 * rng.uniform(-1, 1, (n, n)))


def _paving(rng: np.random.Generator, n: int) -> np.ndarray:
    """Paving slabs: light grey or buff squares with dark joints and per-slab tone."""
    colour = _colour(rng, (0.05, 0.15), (0.0, 0.3), (0.55, 0.85))
    y, x = np.mgrid[0:n, 0:n]
    slabs = 4
    tone = rng.uniform(0.85, 1.1, slabs * slabs)[(y * slabs // n) * slabs + x * slabs // n]
    joint = ((y % (n // slabs)) < 2) | ((x % (n // slabs)) < 2)
    return _finish(np.broadcast_to(colour, (n, n, 3)), np.where(joint, 0.55, tone)
                   + 0.05 * rng.uniform(-1, 1, (n, n)))


WALL_STYLES: dict[str, Callable[[np.random.Generator, int], np.ndarray]] = {
    'plaster': _plaster, 'brick': _brick, 'panels': _panels, 'concrete': _concrete}
FLOOR_STYLES: dict[str, Callable[[np.random.Generator, int], np.ndarray]] = {
    'tiles': _tiles, 'planks': _planks, 'carpet': _carpet, 'concrete': _concrete}
GROUND_STYLES: dict[str, Callable[[np.random.Generator, int], np.ndarray]] = {'grass': _grass, 'paving': _paving}
# Metres one repeat of a texture covers, per style.
STYLE_METRES = {'plaster': 2.0, 'brick': 1.6, 'panels': 2.4, 'concrete': 3.0, 'tiles': 1.2, 'planks': 1.8,
                'carpet': 2.0, 'grass': 3.0, 'paving': 2.0}


def make_texture(rng: np.random.Generator, styles: dict[str, Callable], name: str,
                 style: str | None = None) -> Texture:
    """A texture of the given style (or one drawn at random from `styles`)."""
    style = style or str(rng.choice(sorted(styles)))
    image = styles[style](rng, TEXTURE_PX)
    return Texture(name=f'{name}_{style}', image=np.ascontiguousarray(image), metres=STYLE_METRES[style])


@dataclass(frozen=True)
class Lighting:
    """The lights of a world: a headlight level and one directional 'sun' or ceiling light."""

    headlight: float
    ambient: float
    direction: tuple[float, float, float]
    diffuse: tuple[float, float, float]


def make_lighting(rng: np.random.Generator) -> Lighting:
    """Random brightness, colour temperature and light direction."""
    warmth = rng.uniform(-0.1, 0.1)
    level = rng.uniform(0.45, 0.8)
    azimuth, elevation = rng.uniform(0, 2 * np.pi), rng.uniform(0.6, 1.4)
    direction = (float(np.cos(azimuth) * np.cos(elevation)), float(np.sin(azimuth) * np.cos(elevation)),
                 -float(np.sin(elevation)))
    diffuse = (level * (1 + warmth), level, level * (1 - warmth))
    return Lighting(headlight=float(rng.uniform(0.2, 0.45)), ambient=float(rng.uniform(0.15, 0.35)),
                    direction=direction, diffuse=tuple(float(v) for v in diffuse))
