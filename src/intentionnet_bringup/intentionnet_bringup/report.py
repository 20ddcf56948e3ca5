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
        if layer not in site.local_maps:
            _zoom_to_run(ax, log, layer)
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
    """The floor plan in its own metres, or the GPS layer in UTM, drawn by map-lite's renderer; then the Exits."""
    from intentionnet_common.geometry import Pose2D
    from intentionnet_planner.maplite.render import draw_floor_plan, draw_gps_layer

    if layer in site.local_maps:
        draw_floor_plan(ax, site.local_maps[layer].grid, Pose2D(0.0, 0.0, 0.0), alpha=1.0)
    elif layer == 'utm':
        draw_gps_layer(ax, site)
    for exit_ in site.exits.values():
        if exit_.map == layer:
            ax.plot(*exit_.position, marker='s', color='tab:cyan', ms=6, zorder=7)
            ax.annotate(exit_.id, exit_.position, fontsize=7, color='tab:cyan', zorder=7)


def _draw_layer(ax, log: RunLog, layer: str) -> None:
    """Route, tracks, intention changes, collisions and interventions of one layer."""
    for index, polyline in enumerate(log.planned.get(layer, [])):
        ax.plot(polyline[:, 0], polyline[:, 1], color='tab:blue', lw=2, alpha=0.7, zorder=4,
                label='planned route' if index == 0 else None)
    _plot_track(ax, log.truth, layer, color='tab:green', lw=1.5, zorder=5, label='ground truth')
    _plot_track(ax, log.estimate, layer, color='tab:red', lw=1.0, ls='--', zorder=5, label='localiser estimate')
    for _, where, x, y, word in log.intention_changes:
        if where == layer:
            ax.plot(x, y, marker='o', ms=5, color=INTENTION_COLOURS.get(word, 'k'), zorder=6,
                    label=f'intention: {word}')
    for name, events, marker in (('collision', log.collisions, 'x'), ('intervention', log.interventions, '*')):
        points = [(x, y) for _, where, x, y in events if where == layer]
        if points:
            ax.scatter(*zip(*points, strict=True), marker=marker, color='red', s=60, label=name, zorder=6)


def _zoom_to_run(ax, log: RunLog, layer: str, margin_m: float = 25.0) -> None:
    """Frame the route and the tracks on an outdoor layer (the whole campus would make them specks)."""
    tracked = [(x, y) for samples in (log.truth, log.estimate) for _, where, x, y in samples if where == layer]
    xy = np.concatenate([np.asarray(tracked, float).reshape(-1, 2), *log.planned.get(layer, [])])
    if not len(xy):
        return
    (x0, y0), (x1, y1) = xy.min(axis=0) - margin_m, xy.max(axis=0) + margin_m
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)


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
