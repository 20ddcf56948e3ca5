"""Pictures of a suite: trajectories over the true map, and per-trial bars."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

COLOURS = {'dlm': 'tab:blue', 'lpe': 'tab:cyan', 'pid': 'tab:orange', 'dwa': 'tab:red'}


@dataclass
class Panel:
    """One map with the reference path and every controller's runs over it."""

    title: str
    grid: object
    reference: np.ndarray
    traces: dict[str, list]
    planned: np.ndarray | None = None     # the planner's path, drawn when the panel shows the planner's map
    believed: bool = False                # draw where the robot believed it was (planner frame), not the truth


def trajectories(panels: Sequence[Panel], columns: int = 3):
    """A grid of map panels: free space light, walls dark, runs coloured by controller, interventions as x."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    rows = int(np.ceil(len(panels) / columns))
    figure, axes = plt.subplots(rows, min(columns, len(panels)), figsize=(6 * min(columns, len(panels)), 4.2 * rows),
                                squeeze=False)
    for axis, panel in zip(axes.ravel(), panels, strict=False):
        grid = panel.grid
        extent = [grid.origin[0], grid.origin[0] + grid.width_m, grid.origin[1], grid.origin[1] + grid.height_m]
        axis.imshow(grid.free, origin='lower', cmap='gray', vmin=-0.6, vmax=1.0, extent=extent)
        axis.plot(*panel.reference.T, 'k--', lw=1.0, label='reference path')
        if panel.planned is not None:
            axis.plot(*panel.planned.T, ':', color='tab:green', lw=1.0, label="planner's path (its map)")
        for name, results in panel.traces.items():
            for index, result in enumerate(results):
                xy = result.believed_xy if panel.believed else result.true_xy
                axis.plot(*_split_jumps(xy).T, color=COLOURS.get(name, 'k'), lw=0.9, alpha=0.8,
                          label=name.upper() if index == 0 else None)
                if result.interventions_at and not panel.believed:
                    axis.plot(*np.asarray(result.interventions_at).T, 'x', color=COLOURS.get(name, 'k'), ms=6)
        axis.set_title(panel.title)
        axis.set_aspect('equal')
        axis.legend(loc='upper right', fontsize=7)
    for axis in axes.ravel()[len(panels):]:
        axis.axis('off')
    figure.tight_layout()
    return figure


def trial_bars(groups: Sequence[str], values: dict[str, list[list[float]]], ylabel: str, title: str):
    """Grouped bars: one bar per trial, grouped by setting, coloured by controller."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(max(6, 1.6 * len(groups) * max(1, len(values))), 3.8))
    controllers = [c for c in values if any(values[c])]
    width = 0.8 / max(1, len(controllers))
    for c_index, name in enumerate(controllers):
        for g_index, trials in enumerate(values[name]):
            if not trials:
                continue
            offsets = np.linspace(-width / 2, width / 2, len(trials) + 2)[1:-1] if len(trials) > 1 else [0.0]
            xs = g_index - 0.4 + width * (c_index + 0.5) + np.asarray(offsets) * 0.8
            axis.bar(xs, trials, width=width * 0.8 / max(1, len(trials)), color=COLOURS.get(name, 'k'),
                     label=name.upper() if g_index == 0 else None)
    axis.set_xticks(range(len(groups)), groups)
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    axis.legend(fontsize=8)
    figure.tight_layout()
    return figure


def _split_jumps(xy: np.ndarray, jump_m: float = 1.0) -> np.ndarray:
    """A polyline with NaN breaks where the robot was teleported, so jumps are not drawn as driving."""
    if len(xy) < 2:
        return xy
    gaps = np.flatnonzero(np.linalg.norm(np.diff(xy, axis=0), axis=1) > jump_m) + 1
    return np.insert(xy.astype(float), gaps, np.nan, axis=0)
