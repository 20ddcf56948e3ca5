"""Evaluation configuration: every default here, config/eval.yaml (or --config) overrides it, --quick narrows it."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

from intentionnet_common.config import ConfigError, load_yaml, merge_config
from intentionnet_eval.intervention import InterventionPolicy

SUITES = ('controllers', 'scenarios', 'robustness', 'long-range')
CONTROLLERS = ('dlm', 'lpe', 'pid', 'dwa')

DEFAULTS: dict[str, Any] = {
    'checkpoints': {'dlm': 'models/decision_sim.pt', 'lpe': 'models/lpe_sim.pt'},
    'baselines': 'config/baselines.yaml',
    'controller': 'config/controller.yaml',   # the learned rows run as the controller node runs under this file
    'sim': {'dt_s': 0.1, 'image_width': 112, 'image_height': 112},
    # The goal is reached as the demo's operator and evaluate-policy call it: the planner says stop up to about this
    # far short of the end (its goal radius along its simplified route), and a controller then stands still.
    'trial': {'goal_radius_m': InterventionPolicy().goal_tolerance_m, 'min_speed_mps': 0.2, 'time_slack_s': 60.0,
              'stuck_time_s': 5.0, 'stuck_radius_m': 0.3, 'resume_ahead_m': 1.0, 'lpe_size_px': 64,
              'lpe_width_m': 20.0},
    'controllers': {'tasks': ['a', 'b', 'c', 'd', 'e'], 'controllers': list(CONTROLLERS), 'trials': 1},
    'scenarios': {'corridor_length_m': 70.0, 'controllers': ['dlm', 'dwa', 'pid'], 'trials': 10,
                  'pedestrian_attempts': 15, 'bins': 5},
    'robustness': {'variants': ['original', 'no_obstacles', 'scaled_1.5', 'scaled_1.33', 'hand_drawn'],
                   'controllers': ['dwa', 'dlm'], 'skip': {'dwa': ['scaled_1.33']}, 'trials': 10},
    'long_range': {'site': 'maps/demo_campus', 'routes': [], 'controllers': ['dlm', 'dwa'], 'trials': 1,
                   'off_route_m': 8.0, 'odometry': {'scale_error': 0.01, 'yaw_bias_rad_per_m': 2.0e-5}},
    'quick': {'max_route_m': 35.0, 'trials': 1, 'tasks': ['b'], 'corridor_length_m': 16.0,
              'pedestrian_attempts': 2, 'bins': 2, 'variants': ['original', 'scaled_1.5'], 'routes': ['route_1']},
}


def load_eval_config(path: str | Path | None, root: Path) -> dict[str, Any]:
    """Defaults overlaid with the YAML file (config/eval.yaml under the repository root when none is given)."""
    path = Path(path) if path else root / 'config' / 'eval.yaml'
    overrides = copy.deepcopy(load_yaml(path)) if path.exists() else {}
    robustness = overrides.get('robustness')
    skip = robustness.pop('skip', None) if isinstance(robustness, dict) else None
    merged = merge_config(copy.deepcopy(DEFAULTS), overrides, str(path))
    merged['long_range']['routes'] = _checked_routes(merged['long_range']['routes'], str(path))
    if skip is not None:
        merged['robustness']['skip'] = _checked_skip(skip, str(path))
    _check(merged, str(path))
    node_params(from_root(root, merged['controller']))   # read before any trial runs, not after
    merged['source'] = str(path)
    return merged


def from_root(root: Path, value: str) -> Path:
    """A configured path: relative ones are from the repository root."""
    path = Path(value)
    return path if path.is_absolute() else root / path


def node_params(path: Path) -> dict[str, Any]:
    """The controller node's parameters from its parameter file, which the learned rows run under."""
    from intentionnet_common.params import values_from_file
    from intentionnet_controller.controller_params import PARAMS

    return values_from_file(PARAMS, path)


def _checked_routes(routes: Any, source: str) -> list[dict[str, str]]:
    """Each long-range route: a name, a start and a goal place (MAP_ID:X,Y or gps:LAT,LON), optionally `osm`:
    an OSM file (from the repository root) to walk outdoors on instead of the site."""
    if not isinstance(routes, list):
        raise ConfigError(f'{source}: "long_range.routes" must be a list')
    for index, route in enumerate(routes):
        if not isinstance(route, dict) or not {'name', 'start', 'goal'} <= set(route) <= {'name', 'start', 'goal',
                                                                                          'osm'}:
            raise ConfigError(f'{source}: "long_range.routes[{index}]" needs name, start and goal (and may have osm)')
    return [{k: str(v) for k, v in route.items()} for route in routes]


def _checked_skip(skip: Any, source: str) -> dict[str, list[str]]:
    """Controller -> map variants not run."""
    if not isinstance(skip, dict) or not all(isinstance(v, list) for v in skip.values()):
        raise ConfigError(f'{source}: "robustness.skip" must map a controller to a list of variants')
    return {str(k): [str(x) for x in v] for k, v in skip.items()}


def _check(config: dict[str, Any], source: str) -> None:
    """Names that must be known: controllers, tasks, variants."""
    for suite in ('controllers', 'scenarios', 'robustness', 'long_range'):
        unknown = set(config[suite]['controllers']) - set(CONTROLLERS)
        if unknown:
            raise ConfigError(f'{source}: "{suite}.controllers" has unknown {sorted(unknown)} '
                              f'(known: {", ".join(CONTROLLERS)})')
        if config[suite]['trials'] < 1:
            raise ConfigError(f'{source}: "{suite}.trials" must be at least 1')
    from intentionnet_eval.suites.maps import TABLE1_TASKS, VARIANTS

    unknown_tasks = set(config['controllers']['tasks']) - set(TABLE1_TASKS)
    if unknown_tasks:
        raise ConfigError(f'{source}: "controllers.tasks" has unknown {sorted(unknown_tasks)} '
                          f'(known: {", ".join(TABLE1_TASKS)})')
    unknown_variants = set(config['robustness']['variants']) - set(VARIANTS)
    if unknown_variants:
        raise ConfigError(f'{source}: "robustness.variants" has unknown {sorted(unknown_variants)} '
                          f'(known: {", ".join(VARIANTS)})')
