"""A picture of a site like the paper's figure 5: GPS layer, floor plans, Exits and the three kinds of edges."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_planner.maplite.occupancy import OccupancyMap
from intentionnet_planner.maplite.site import Site

EDGE_STYLE = {'intra': ('black', 'intra-map'), 'inter_map': ('tab:cyan', 'inter-map'),
              'inter_layer': ('tab:green', 'inter-layer')}
EXIT_MARKERS = {'stairs': ('s', 'tab:purple'), 'linkway': ('D', 'tab:orange'), 'outdoors': ('o', 'tab:red')}
GAP_M = 15.0


def figure_frames(site: Site) -> dict[str, Pose2D]:
    """Where each floor plan is drawn: at its UTM placement (lowest floor of a building) or in a row beside."""
    frames: dict[str, Pose2D] = {}
    taken: set[tuple[float, float, float]] = set()
    for map_id in sorted(site.local_maps, key=lambda m: (str(site.local_maps[m].floor), m)):
        pose = site.map_to_utm(map_id)
        key = None if pose is None else (round(pose.x, 1), round(pose.y, 1), round(pose.yaw, 3))
        if site.gps_layer is not None and key is not None and key not in taken:
            frames[map_id] = pose
            taken.add(key)
    x, y = _beside_start(site, frames)
    for map_id in sorted(site.local_maps):
        if map_id in frames:
            continue
        grid = site.local_maps[map_id].grid
        frames[map_id] = Pose2D(x - grid.origin[0], y - grid.origin[1], 0.0)
        x += grid.width_m + GAP_M
    return frames


def _beside_start(site: Site, frames: dict[str, Pose2D]) -> tuple[float, float]:
    """Bottom-left corner of the row of unplaced floor plans: right of everything placed."""
    if site.gps_layer is None or site.gps_layer.graph.number_of_nodes() == 0:
        return 0.0, 0.0
    xs = [d['x'] for _, d in site.gps_layer.graph.nodes(data=True)]
    ys = [d['y'] for _, d in site.gps_layer.graph.nodes(data=True)]
    return max(xs) + 2 * GAP_M, min(ys)


def _exit_xy(site: Site, frames: dict[str, Pose2D], node: str) -> tuple[float, float]:
    """Figure position of a connectivity node (an Exit on its drawn floor plan, or a GPS-layer node)."""
    if node in site.exits:
        exit_ = site.exits[node]
        placed = frames[exit_.map].compose(Pose2D(*exit_.position, 0.0))
        return placed.x, placed.y
    data = site.connectivity.nodes[node]
    return data['x'], data['y']


def draw_gps_layer(ax, site: Site, building_colour: str = '0.85', way_colour: str = '0.45') -> None:
    """Building footprints and walkable ways of the GPS layer, if any, on a matplotlib axis in UTM."""
    if site.gps_layer is None:
        return
    for polygon in site.gps_layer.buildings:
        ax.fill(*polygon.exterior.xy, color=building_colour, zorder=1)
    for line in site.gps_layer.walkways:
        ax.plot(*line.xy, color=way_colour, linewidth=1.2, zorder=2)


def draw_floor_plan(ax, grid: OccupancyMap, pose: Pose2D, label: str | None = None,
                    alpha: float = 0.85) -> list[tuple[float, float]]:
    """A floor plan (free white, unknown grey, occupied dark) drawn at `pose`; its four corners in the figure."""
    from matplotlib.transforms import Affine2D

    picture = np.where(grid.free & ~grid.unknown, 1.0, np.where(grid.unknown, 0.7, 0.15))
    extent = (grid.origin[0], grid.origin[0] + grid.width_m, grid.origin[1], grid.origin[1] + grid.height_m)
    to_figure = Affine2D().rotate(pose.yaw).translate(pose.x, pose.y)
    ax.imshow(picture, origin='lower', extent=extent, cmap='gray', vmin=0, vmax=1, alpha=alpha,
              transform=to_figure + ax.transData, zorder=3, interpolation='nearest')
    ax.text(*to_figure.transform((extent[0], extent[3])), f' {label or grid.map_id}', fontsize=8, va='bottom',
            zorder=6)
    return [tuple(to_figure.transform((x, y))) for x in extent[:2] for y in extent[2:]]


def _fit_limits(ax, site: Site, corners: list[tuple[float, float]]) -> None:
    """Axis limits around the walk graph and the drawn floor plans (imshow's transform defeats autoscaling)."""
    points = list(corners)
    if site.gps_layer is not None:
        points += [(d['x'], d['y']) for _, d in site.gps_layer.graph.nodes(data=True)]
    if not points:
        return
    xs, ys = zip(*points, strict=True)
    margin = 0.03 * max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
    ax.set_xlim(min(xs) - margin, max(xs) + margin)
    ax.set_ylim(min(ys) - margin, max(ys) + margin)


def render_site(site: Site, out: str | Path, dpi: int = 150) -> Path:
    """Write the PNG and return its path."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    frames = figure_frames(site)
    fig, ax = plt.subplots(figsize=(12, 8))
    draw_gps_layer(ax, site)
    corners: list[tuple[float, float]] = []
    for map_id, pose in frames.items():
        corners += draw_floor_plan(ax, site.local_maps[map_id].grid, pose)
    for u, v, data in site.connectivity.edges(data=True):
        colour = EDGE_STYLE[data['kind']][0]
        (x0, y0), (x1, y1) = _exit_xy(site, frames, u), _exit_xy(site, frames, v)
        ax.plot([x0, x1], [y0, y1], color=colour, linewidth=1.4, zorder=4)
    for ident, exit_ in site.exits.items():
        marker, colour = EXIT_MARKERS[exit_.type]
        ax.scatter(*_exit_xy(site, frames, ident), marker=marker, color=colour, s=28, zorder=5, edgecolors='k')
    handles = [Line2D([], [], color=c, label=name) for c, name in EDGE_STYLE.values()]
    handles += [Line2D([], [], marker=m, color=c, linestyle='', label=f'{kind} Exit')
                for kind, (m, c) in EXIT_MARKERS.items()]
    if site.gps_layer is not None:
        handles.append(Line2D([], [], color='0.45', label='walkable OSM ways'))
    ax.legend(handles=handles, loc='upper left', fontsize=8)
    _fit_limits(ax, site, corners)
    ax.set_aspect('equal')
    ax.set_title(f'site {site.name}: {len(site.local_maps)} floor plans, {len(site.exits)} Exits')
    ax.set_xlabel('easting [m]' if site.gps_layer is not None else 'x [m]')
    ax.set_ylabel('northing [m]' if site.gps_layer is not None else 'y [m]')
    ax.ticklabel_format(useOffset=False, style='plain')
    ax.tick_params(axis='x', labelrotation=30)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi, bbox_inches='tight')
    plt.close(fig)
    return out
