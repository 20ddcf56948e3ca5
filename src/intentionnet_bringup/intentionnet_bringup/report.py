"""The picture of a run: per layer, the map, the planned route, the true and estimated tracks, events."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from intentionnet_bringup.run_log import RunLog

INTENTION_COLOURS = {'left': 'tab:purple', 'right': 'tab:orange', 'forward': 'tab:gray', 'stop': 'black'}


def draw_report(site, log: RunLog, out_png: Path, title: str) -> None:
    """One panel per layer the run touched, in visiting order."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    layers = log.layers() or ['utm']
    columns = min(3, len(layers))
    rows = math.ceil(len(layers) / columns)
    fig, axes = plt.subplots(rows, columns, figsize=(6.5 * columns, 5.5 * rows + 1.2), squeeze=False)
    for ax, layer in zip(axes.flat, layers, strict=False):
        _draw_background(ax, site, layer)
        _draw_layer(ax, log, layer)
        ax.set_title(layer)
        ax.set_aspect('equal')
        ax.set_xlabel('x [m]')
        ax.set_ylabel('y [m]')
    for ax in list(axes.flat)[len(layers):]:
        ax.axis('off')
    by_label: dict[str, object] = {}
    for ax in axes.flat:
        handles, labels = ax.get_legend_handles_labels()
        for handle, label in zip(handles, labels, strict=True):
            by_label.setdefault(label, handle)
    fig.legend(list(by_label.values()), list(by_label.keys()), loc='lower center', ncol=4, fontsize=9)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 1.0 / (5.5 * rows + 1.2), 1, 0.96))
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


def _draw_background(ax, site, layer: str) -> None:
    """The floor plan as an image in metres, or the GPS layer's walkways and buildings."""
    if layer in getattr(site, 'local_maps', {}):
        grid = site.local_maps[layer].grid
        extent = (grid.origin[0], grid.origin[0] + grid.width_m, grid.origin[1], grid.origin[1] + grid.height_m)
        ax.imshow(np.where(grid.free, 1.0, 0.25), origin='lower', extent=extent, cmap='gray', vmin=0, vmax=1)
    elif layer == 'utm' and getattr(site, 'gps_layer', None) is not None:
        for polygon in site.gps_layer.buildings:
            x, y = polygon.exterior.xy
            ax.fill(x, y, color='0.8', lw=0)
        for line in site.gps_layer.walkways:
            x, y = line.xy
            ax.plot(x, y, color='0.6', lw=1)
    for exit_ in getattr(site, 'exits', {}).values():
        if exit_.map == layer:
            ax.plot(*exit_.position, marker='s', color='tab:cyan', ms=6)
            ax.annotate(exit_.id, exit_.position, fontsize=7, color='tab:cyan')


def _draw_layer(ax, log: RunLog, layer: str) -> None:
    """Route, tracks, intention changes, collisions and interventions of one layer."""
    for index, polyline in enumerate(log.planned.get(layer, [])):
        ax.plot(polyline[:, 0], polyline[:, 1], color='tab:blue', lw=2, alpha=0.7,
                label='planned route' if index == 0 else None)
    _plot_track(ax, log.truth, layer, color='tab:green', lw=1.5, label='ground truth')
    _plot_track(ax, log.estimate, layer, color='tab:red', lw=1.0, ls='--', label='localiser estimate')
    for _, where, x, y, word in log.intention_changes:
        if where == layer:
            ax.plot(x, y, marker='o', ms=5, color=INTENTION_COLOURS.get(word, 'k'), label=f'intention: {word}')
    for name, events, marker in (('collision', log.collisions, 'x'), ('intervention', log.interventions, '*')):
        points = [(x, y) for _, where, x, y in events if where == layer]
        if points:
            ax.scatter(*zip(*points, strict=True), marker=marker, color='red', s=60, label=name, zorder=5)


def _plot_track(ax, samples, layer: str, **style) -> None:
    """A track split where it leaves and re-enters the layer."""
    xs, ys, first = [], [], True
    for _, where, x, y in [*samples, (0.0, None, np.nan, np.nan)]:
        if where == layer:
            xs.append(x)
            ys.append(y)
        elif xs:
            ax.plot(xs, ys, **(style if first else {k: v for k, v in style.items() if k != 'label'}))
            xs, ys, first = [], [], False
