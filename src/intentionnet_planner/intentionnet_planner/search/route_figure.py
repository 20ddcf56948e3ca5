"""A picture of a planned route over the site: floor plans, walkways, the route per layer and its intentions."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from intentionnet_planner.search.config import UTM
from intentionnet_planner.search.route import Route

WORD_COLOURS = {'left': 'tab:orange', 'right': 'tab:purple', 'stop': 'tab:red'}


def render_route(site, route: Route, out: str | Path, dpi: int = 150) -> Path:
    """Write the PNG (atomically) and return its path."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle
    from matplotlib.transforms import Affine2D

    from intentionnet_planner.maplite.render import figure_frames

    frames = figure_frames(site)
    place = {UTM: Affine2D()}
    place.update({map_id: Affine2D().rotate(pose.yaw).translate(pose.x, pose.y) for map_id, pose in frames.items()})
    fig, ax = plt.subplots(figsize=(12, 8))
    if site.gps_layer is not None:
        for polygon in site.gps_layer.buildings:
            ax.fill(*polygon.exterior.xy, color='0.88', zorder=1)
        for line in site.gps_layer.walkways:
            ax.plot(*line.xy, color='0.6', linewidth=1.0, zorder=2)
    for map_id in dict.fromkeys(layer for layer in route.layers if layer != UTM):
        grid = site.local_maps[map_id].grid
        picture = np.where(grid.free & ~grid.unknown, 1.0, np.where(grid.unknown, 0.7, 0.15))
        extent = (grid.origin[0], grid.origin[0] + grid.width_m, grid.origin[1], grid.origin[1] + grid.height_m)
        ax.imshow(picture, origin='lower', extent=extent, cmap='gray', vmin=0, vmax=1, alpha=0.9,
                  transform=place[map_id] + ax.transData, zorder=3, interpolation='nearest')
        ax.text(*place[map_id].transform((extent[0], extent[3])), f' {map_id}', fontsize=8, va='bottom', zorder=6)
    points = []
    for leg in route.legs:
        path = place[leg.layer].transform(leg.path)
        control = place[leg.layer].transform(leg.control)
        points.append(path)
        ax.plot(*path.T, color='tab:blue', linewidth=2.0, zorder=4)
        ax.plot(*control.T, 's', color='tab:blue', markersize=3, zorder=5)
    for intention in route.intentions:
        x, y = place[intention.layer].transform(intention.position)
        colour = WORD_COLOURS.get(intention.word, 'k')
        ax.add_patch(Circle((x, y), intention.radius, fill=False, color=colour, linewidth=1.0, zorder=5))
        ax.text(x, y, f' {intention.word}', color=colour, fontsize=8, fontweight='bold', zorder=7)
    for leg in route.legs[1:]:
        x, y = place[leg.layer].transform(leg.control[0])
        ax.plot(x, y, 'o', color='tab:green', markersize=6, zorder=6)
        ax.text(x, y, f' {leg.entry_exit}', color='tab:green', fontsize=7, va='top', zorder=7)
    everything = np.vstack(points)
    margin = 10.0 + 0.05 * float(np.ptp(everything, axis=0).max())
    ax.set_xlim(everything[:, 0].min() - margin, everything[:, 0].max() + margin)
    ax.set_ylim(everything[:, 1].min() - margin, everything[:, 1].max() + margin)
    ax.set_aspect('equal')
    ax.set_title(f'{site.name}: {route.length_m:.0f} m through {" > ".join(route.layers)}')
    ax.set_xlabel('easting [m]' if site.gps_layer is not None else 'x [m]')
    ax.set_ylabel('northing [m]' if site.gps_layer is not None else 'y [m]')
    ax.ticklabel_format(useOffset=False, style='plain')
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f'.{out.name}.partial.png')
    fig.savefig(partial, dpi=dpi, bbox_inches='tight')
    plt.close(fig)
    partial.replace(out)
    return out
