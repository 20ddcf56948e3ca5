"""Baseline configuration: defaults in the dataclasses, overrides from config/baselines.yaml (a ROS params file)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from intentionnet_common.config import ConfigError, load_yaml, merge_config
from intentionnet_eval.baselines.dwa import DWAController, DWAParams
from intentionnet_eval.baselines.path import VelocityLimits
from intentionnet_eval.baselines.pid import PIDGains, PIDTracker

METHODS = ('pid', 'dwa')


@dataclass(frozen=True)
class NodeTiming:
    """How often the node commands and when its inputs count as stale."""

    rate_hz: float = 10.0
    stale_timeout_s: float = 0.5


@dataclass(frozen=True)
class BaselineConfig:
    """Everything a baseline needs: which one, the robot's limits and each method's parameters."""

    method: str = 'dwa'
    node: NodeTiming = field(default_factory=NodeTiming)
    limits: VelocityLimits = field(default_factory=VelocityLimits)
    pid: PIDGains = field(default_factory=PIDGains)
    dwa: DWAParams = field(default_factory=DWAParams)

    def to_dict(self) -> dict[str, Any]:
        """Nested plain form (what the YAML holds under ros__parameters)."""
        return asdict(self)


# Descriptions and ranges of the ROS parameters, by dotted name; the defaults come from the dataclasses.
PARAM_DOCS: dict[str, tuple[str, float | None, float | None]] = {
    'method': ('which baseline drives: pid (no obstacle avoidance) or dwa (avoids what the scan sees)', None, None),
    'node.rate_hz': ('cmd_vel rate', 1.0, 100.0),
    'node.stale_timeout_s': ('an input older than this stops the robot (zero Twist)', 0.05, 10.0),
    'limits.max_linear_mps': ('forward speed limit', 0.0, 3.0),
    'limits.min_linear_mps': ('slowest (most negative) linear speed allowed', -1.0, 1.0),
    'limits.max_angular_radps': ('turn rate limit', 0.0, 3.0),
    'limits.max_linear_accel': ('linear acceleration limit (m/s²)', 0.01, 10.0),
    'limits.max_angular_accel': ('angular acceleration limit (rad/s²)', 0.01, 20.0),
    'pid.kp': ('proportional gain on the heading error to the lookahead point', 0.0, 20.0),
    'pid.ki': ('integral gain', 0.0, 10.0),
    'pid.kd': ('derivative gain', 0.0, 10.0),
    'pid.integral_limit': ('anti-windup bound of the integral (rad s)', 0.0, 10.0),
    'pid.lookahead_m': ('distance ahead on the path to steer at', 0.1, 10.0),
    'pid.rotate_in_place_rad': ('turn on the spot when the heading error exceeds this', 0.1, 3.2),
    'pid.goal_tolerance_m': ('stop within this of the path end', 0.05, 5.0),
    'pid.slow_down_m': ('slow down linearly over this distance to the end', 0.0, 10.0),
    'dwa.predict_time_s': ('horizon each sampled command is rolled out over', 0.2, 10.0),
    'dwa.sim_step_s': ('rollout time step', 0.01, 1.0),
    'dwa.linear_samples': ('samples of linear speed in the dynamic window', 1, 50),
    'dwa.angular_samples': ('samples of angular speed in the dynamic window', 1, 100),
    'dwa.lookahead_m': ('distance ahead on the path of the heading target', 0.1, 10.0),
    'dwa.goal_tolerance_m': ('stop within this of the path end', 0.05, 5.0),
    'dwa.footprint_length_m': ('robot rectangle, along x', 0.1, 3.0),
    'dwa.footprint_width_m': ('robot rectangle, along y', 0.1, 3.0),
    'dwa.safety_margin_m': ('a trajectory passing closer than this to a scan point is not admissible', 0.0, 1.0),
    'dwa.obstacle_range_m': ('scan returns farther than this are ignored', 0.5, 30.0),
    'dwa.obstacle_cell_m': ('scan returns are thinned to one per cell of this size', 0.005, 0.5),
    'dwa.arc_look_m': ('free arc length (Fox\'s dist) is measured up to this; longer scores no better', 0.5, 20.0),
    'dwa.arc_step_m': ('sampling step along each arc', 0.01, 1.0),
    'dwa.room_cap_m': ('free arc beyond this adds nothing to the clearance score', 0.1, 20.0),
    'dwa.probe_speed_fraction': ('slower commands are judged by the arc they trace at this share of top speed',
                                 0.01, 1.0),
    'dwa.heading_weight': ('weight of pointing at the lookahead target', 0.0, 10.0),
    'dwa.path_weight': ('weight of ending close to the path', 0.0, 10.0),
    'dwa.clearance_weight': ('weight of clearance from obstacles', 0.0, 10.0),
    'dwa.velocity_weight': ('weight of speed', 0.0, 10.0),
}


def default_dict() -> dict[str, Any]:
    """The defaults as a nested mapping."""
    return BaselineConfig().to_dict()


def config_from_dict(values: dict[str, Any], source: str = '<dict>') -> BaselineConfig:
    """A checked configuration from a nested mapping over the defaults (unknown keys are errors)."""
    merged = merge_config(default_dict(), values, source)
    if merged['method'] not in METHODS:
        raise ConfigError(f'{source}: "method" must be one of {", ".join(METHODS)}, got {merged["method"]!r}')
    for key in ('linear_samples', 'angular_samples'):
        if merged['dwa'][key] < 1:
            raise ConfigError(f'{source}: "dwa.{key}" must be at least 1, got {merged["dwa"][key]}')
    if merged['limits']['min_linear_mps'] > merged['limits']['max_linear_mps']:
        raise ConfigError(f'{source}: "limits.min_linear_mps" must not exceed "limits.max_linear_mps"')
    return BaselineConfig(method=merged['method'], node=NodeTiming(**merged['node']),
                          limits=VelocityLimits(**merged['limits']), pid=PIDGains(**merged['pid']),
                          dwa=DWAParams(**merged['dwa']))


def ros_parameters(document: dict[str, Any], source: str) -> dict[str, Any]:
    """The `ros__parameters` mapping of a params file (under `/**` or a node name), or the document itself."""
    for key, value in document.items():
        if isinstance(value, dict) and 'ros__parameters' in value:
            if not isinstance(value['ros__parameters'], dict):
                raise ConfigError(f'{source}: "{key}.ros__parameters" must be a mapping')
            return value['ros__parameters']
    return document


def load_baseline_config(path: str | Path | None = None) -> BaselineConfig:
    """Defaults overlaid with a YAML file (a ROS params file or a plain mapping)."""
    if path is None:
        return BaselineConfig()
    return config_from_dict(ros_parameters(load_yaml(path), str(path)), str(path))


def flatten(values: dict[str, Any], prefix: str = '') -> dict[str, Any]:
    """Nested mapping to dotted names (how ROS names nested parameters)."""
    flat: dict[str, Any] = {}
    for key, value in values.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def unflatten(flat: dict[str, Any]) -> dict[str, Any]:
    """Dotted names back to a nested mapping."""
    nested: dict[str, Any] = {}
    for name, value in flat.items():
        *parents, leaf = name.split('.')
        level = nested
        for parent in parents:
            level = level.setdefault(parent, {})
        level[leaf] = value
    return nested


def make_baseline(config: BaselineConfig, method: str | None = None) -> PIDTracker | DWAController:
    """The controller the configuration (or an explicit `method`) names."""
    method = method or config.method
    if method == 'pid':
        return PIDTracker(config.pid, config.limits)
    if method == 'dwa':
        return DWAController(config.dwa, config.limits)
    raise ConfigError(f'unknown baseline method {method!r} (known: {", ".join(METHODS)})')

