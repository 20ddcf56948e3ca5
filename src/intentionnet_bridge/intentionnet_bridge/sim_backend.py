"""Build the simulated Spot the bridge node drives: a world from a site or a floor plan, a scenario, a start pose."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from intentionnet_bridge.sim import SimWorld, SpotSim, WorldError
from intentionnet_common.geometry import Pose2D


def parse_pose(text: str) -> tuple[str, Pose2D]:
    """'LAYER:X,Y[,YAW]' (metres, radians) -> (layer, pose)."""
    layer, sep, rest = text.partition(':')
    try:
        values = [float(v) for v in rest.split(',')]
    except ValueError:
        values = []
    if not sep or not layer or len(values) not in (2, 3):
        raise WorldError(f'start pose "{text}": expected LAYER:X,Y or LAYER:X,Y,YAW')
    return layer, Pose2D(values[0], values[1], values[2] if len(values) == 3 else 0.0)


def build_world(settings: dict[str, Any]) -> SimWorld:
    """The world named by `site` (a site bundle) or `map_yaml` (one floor plan); exactly one must be given."""
    site, map_yaml, scenario = settings['site'], settings['map_yaml'], scenario_path(settings['scenario'])
    if bool(site) == bool(map_yaml):
        raise WorldError('give exactly one of the parameters "site" (a site bundle) and "map_yaml" (a floor plan)')
    if site:
        from intentionnet_planner.maplite import SiteError, load_site

        try:
            loaded = load_site(site)
        except SiteError as exc:
            raise WorldError(f'site {site} cannot be loaded: ' + '; '.join(exc.problems)) from exc
        return SimWorld.from_site(loaded, scenario=scenario, seed=settings['seed'])
    from intentionnet_planner.maplite import MapFileError, load_map_yaml

    try:
        grid = load_map_yaml(map_yaml)
    except MapFileError as exc:
        raise WorldError(str(exc)) from exc
    latitude, longitude = settings['gps_datum_lat'], settings['gps_datum_lon']
    gps = None if math.isnan(latitude) or math.isnan(longitude) else (latitude, longitude)
    return SimWorld.from_grid(grid, seed=settings['seed'], scenario=scenario, gps=gps)


def roomiest_pose(sim: SpotSim, layer: str) -> Pose2D:
    """A free pose with the most clearance on a layer, for runs that name no start."""
    from scipy.ndimage import distance_transform_edt

    grid = sim.world.layers[layer].collision
    clearance = distance_transform_edt(~grid.blocked)
    for index in np.argsort(clearance, axis=None)[::-1][:200]:
        row, col = np.unravel_index(index, clearance.shape)
        x = grid.origin[0] + (col + 0.5) * grid.resolution
        y = grid.origin[1] + (row + 0.5) * grid.resolution
        for yaw in np.linspace(0, 2 * math.pi, 8, endpoint=False):
            pose = Pose2D(float(x), float(y), float(yaw))
            if sim.collision_at(layer, pose) is None:
                return pose
    raise WorldError(f'layer "{layer}": no place where the robot fits')


def build_sim(settings: dict[str, Any]) -> SpotSim:
    """World, robot and its start pose from the node's parameters."""
    world = build_world(settings)
    sim = SpotSim(world, {'dt_s': settings['dt_s'], 'image_width': settings['image_width'],
                          'image_height': settings['image_height'], 'seed': settings['seed']})
    if settings['start']:
        layer, pose = parse_pose(settings['start'])
    else:
        layer = next(iter(world.layers))
        pose = roomiest_pose(sim, layer)
    sim.reset(layer, pose)
    return sim


def scenario_path(value: str) -> str | None:
    """An empty parameter means no scenario; otherwise the file must exist."""
    if not value:
        return None
    if not Path(value).is_file():
        raise WorldError(f'scenario file {value} not found')
    return value
