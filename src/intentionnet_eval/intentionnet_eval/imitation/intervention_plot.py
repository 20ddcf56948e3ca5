"""Close-ups of an evaluation's interventions: the map round each one, the body's approach and the route.

A table says a policy touched a wall 14 times; these pictures say where and how (a door taken on the diagonal, a
rear corner swung into a shelf), which is what decides the next fix.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

CLOSE_UP_RADIUS_M = 4.0
MAX_CLOSE_UPS = 16
COLUMNS = 4


def close_up_events(report: dict[str, Any], limit: int = MAX_CLOSE_UPS) -> list[tuple[str, dict, dict]]:
    """(controller, episode, event) of the report's interventions that carry an approach, in report order."""
    found = [(name, episode, event) for name, episodes in report['episodes'].items() for episode in episodes
             for event in episode['interventions_log'] if event.get('approach')]
    return found[:limit]


def body_outline(x: float, y: float, yaw: float, body_m: tuple[float, float]) -> np.ndarray:
    """The body's rectangle (closed, 5 x 2) at a pose."""
    half_l, half_w = body_m[0] / 2, body_m[1] / 2
    corners = np.array([[half_l, half_w], [half_l, -half_w], [-half_l, -half_w], [-half_l, half_w], [half_l, half_w]])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack([x + c * corners[:, 0] - s * corners[:, 1], y + s * corners[:, 0] + c * corners[:, 1]])


def map_shades(walls, drivable) -> tuple[np.ndarray, list[float]]:
    """An image of two occupancy maps of one world (walls black, furniture or off the walkway grey, free white)
    and its extent in metres for imshow(origin='lower')."""
    shade = np.ones(walls.shape, float)
    shade[~drivable.free] = 0.7
    shade[~walls.free] = 0.0
    x0, y0 = walls.origin
    return shade, [x0, x0 + walls.shape[1] * walls.resolution, y0, y0 + walls.shape[0] * walls.resolution]


def plot_interventions(report: dict[str, Any], maps_of: Callable[[str], tuple[Any, Any]], path: Path,
                       body_m: tuple[float, float], limit: int = MAX_CLOSE_UPS) -> int:
    """Draw up to `limit` close-ups into one PNG (written whole or not at all); returns how many were drawn.

    Each shows the body where the operator stepped in (red), its approach (green), the route (dashed, a dot where
    it goes on). maps_of(world name) gives the world's (walls, drivable) OccupancyMaps."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    events = close_up_events(report, limit)
    if not events:
        return 0
    rows = math.ceil(len(events) / COLUMNS)
    columns = min(COLUMNS, len(events))
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 3.4 * rows), squeeze=False)
    for ax, (name, episode, event) in zip(axes.ravel(), events, strict=False):   # more axes than events
        shade, extent = map_shades(*maps_of(episode['world']))
        ax.imshow(shade, origin='lower', extent=extent, cmap='gray', vmin=0.0, vmax=1.0, interpolation='nearest')
        route = np.asarray(event['route_near'], float).reshape(-1, 2)
        ax.plot(route[:, 0], route[:, 1], '--', color='tab:blue', lw=1.0)
        ax.plot(route[-1, 0], route[-1, 1], 'o', color='tab:blue', ms=3)   # the way on
        for x, y, yaw in event['approach']:
            ax.plot(*body_outline(x, y, yaw, body_m).T, color='tab:green', lw=0.5)
        ax.plot(*body_outline(event['x'], event['y'], event['yaw'], body_m).T, color='tab:red', lw=1.5)
        ax.set_xlim(event['x'] - CLOSE_UP_RADIUS_M, event['x'] + CLOSE_UP_RADIUS_M)
        ax.set_ylim(event['y'] - CLOSE_UP_RADIUS_M, event['y'] + CLOSE_UP_RADIUS_M)
        ax.set_title(f'{name}: {episode["world"]} route {episode["index"]}\n{event["cause"]} at '
                     f'{event["route_s_m"]:.0f} m, "{event["word"]}", {event["linear_mps"]:.2f} m/s', fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in axes.ravel()[len(events):]:
        ax.axis('off')
    from matplotlib.lines import Line2D

    key = [Line2D([], [], color='tab:red', lw=1.5, label='stepped in here'),
           Line2D([], [], color='tab:green', lw=0.5, label='the 8 s before'),
           Line2D([], [], color='tab:blue', ls='--', label='route (dot: onwards)'),
           Line2D([], [], color='0.7', lw=4, label='furniture, off path')]
    wide = columns >= 3
    fig.legend(handles=key, loc='lower center', ncol=4 if wide else 2, fontsize=6, frameon=False)
    fig.tight_layout(rect=(0.0, (0.05 if wide else 0.1) / rows, 1.0, 1.0))   # room for the key below
    tmp = path.with_name(f'.{path.stem}.tmp.png')
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    tmp.replace(path)
    return len(events)
