"""Planner settings with their defaults in this one place (the node, the CLI and config/planner.yaml use them)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

UTM = 'utm'  # the layer name of the GPS map layer (poses in UTM metres); floor plans use their map id
# The settings that decide which DLM word is issued where: a controller learns the timing of the rule it was
# trained under, so it is recorded with the data and checked before a checkpoint is driven.
INTENTION_RULE_KEYS = ('rdp_tolerance_m', 'turn_threshold_deg', 'min_influence_radius_m', 'max_influence_radius_m',
                       'turn_merge_m', 'end_trim_m', 'turn_lookahead_m', 'goal_radius_m')
# Turning round (turn_round_*) is not part of the rule: it never moves a turn along the route, it only speaks
# where the route gives no word (the robot faces away from it), and any controller obeys left / right there.


@dataclass(frozen=True)
class PlannerConfig:
    """How routes are searched, simplified into intentions and tracked; lengths in metres."""

    rdp_tolerance_m: float = 0.75
    turn_threshold_deg: float = 35.0
    min_influence_radius_m: float = 0.0
    max_influence_radius_m: float = 5.0
    turn_merge_m: float = 3.0
    end_trim_m: float = 1.5
    turn_lookahead_m: float = 2.0
    goal_radius_m: float = 1.0
    snap_distance_m: float = 1.0
    centre_clearance_m: float = 1.1
    gps_access_max_m: float = 60.0
    exit_reach_m: float = 1.0
    progress_window_m: float = 8.0
    off_route_distance_m: float = 3.0
    off_route_distance_gps_m: float = 12.0
    off_route_updates: int = 20
    turn_round_deg: float = 100.0
    turn_round_done_deg: float = 45.0
    turn_round_lookahead_m: float = 1.5

    @property
    def influence_radius_range(self) -> tuple[float, float]:
        """The bounds a turn's influence radius (its distance to the nearest midpoint) is clipped to."""
        return self.min_influence_radius_m, self.max_influence_radius_m

    @property
    def turn_threshold_rad(self) -> float:
        """The turn threshold in radians."""
        return math.radians(self.turn_threshold_deg)

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping, for JSON and ROS parameters."""
        return asdict(self)

    def intention_rule(self) -> dict[str, float]:
        """The DLM settings a recording is made under (INTENTION_RULE_KEYS)."""
        return {key: getattr(self, key) for key in INTENTION_RULE_KEYS}

    def intention_rule_differences(self, recorded: dict[str, Any]) -> list[str]:
        """'key: recorded -> this' for each DLM setting another rule (a checkpoint's training data) sets otherwise."""
        from intentionnet_common.intention_rule import rule_differences

        return rule_differences(recorded, self.intention_rule())

    def check_trained_rule(self, trained: dict[str, Any] | None, checkpoint: str) -> None:
        """ConfigError naming the checkpoint and every setting when it was trained under another DLM rule: it would
        turn at other moments than its data taught it. A checkpoint that does not say (None) is not checked."""
        from intentionnet_common.config import ConfigError

        differences = [] if trained is None else self.intention_rule_differences(trained)
        if differences:
            raise ConfigError(f'{checkpoint}: trained on intentions issued under another rule than these planner '
                              f'settings ({"; ".join(differences)}, trained -> here); drive it under the rule it '
                              'was trained under')

    @classmethod
    def from_mapping(cls, values: dict[str, Any], source: str = '<config>') -> PlannerConfig:
        """Overlay known keys on the defaults; an unknown key or a wrong type is an error naming it."""
        from intentionnet_common.config import merge_config

        merged = merge_config(cls().to_dict(), values, source)
        config = cls(**merged)
        config.check(source)
        return config

    def check(self, source: str = '<config>') -> None:
        """Every value is in range, or ValueError names the key."""
        for item in fields(self):
            value = getattr(self, item.name)
            if value < 0 or (value == 0 and item.name in _POSITIVE):
                raise ValueError(f'{source}: "{item.name}" must be {"> 0" if item.name in _POSITIVE else ">= 0"}, '
                                 f'got {value!r}')
        if self.max_influence_radius_m < self.min_influence_radius_m:
            raise ValueError(f'{source}: "max_influence_radius_m" ({self.max_influence_radius_m}) must not be below '
                             f'"min_influence_radius_m" ({self.min_influence_radius_m})')
        if not 0 < self.turn_threshold_deg < 180:
            raise ValueError(f'{source}: "turn_threshold_deg" must lie in (0, 180), got {self.turn_threshold_deg}')
        if not 0 < self.turn_round_done_deg <= self.turn_round_deg <= 180:
            raise ValueError(f'{source}: "turn_round_done_deg" ({self.turn_round_done_deg}) and "turn_round_deg" '
                             f'({self.turn_round_deg}) must satisfy 0 < done <= start <= 180')


_POSITIVE = {'rdp_tolerance_m', 'turn_threshold_deg', 'progress_window_m', 'off_route_distance_m',
             'off_route_distance_gps_m', 'off_route_updates', 'exit_reach_m',
             'max_influence_radius_m'}

FIELD_HELP = {
    'rdp_tolerance_m': 'Ramer-Douglas-Peucker tolerance of every path before intentions are read off it',
    'turn_threshold_deg': 'heading change at a control point beyond which the intention is left / right',
    'min_influence_radius_m': 'a turn intention holds at least this far around its control point',
    'max_influence_radius_m': 'and at most this far (else up to the nearest midpoint; paper figure 6: 5)',
    'turn_merge_m': 'bends closer than this along the path add up into one turn (A* cuts corners in two)',
    'end_trim_m': 'bends this close to a leg end (start, Exit, goal) are ignored: a doorway a step aside',
    'turn_lookahead_m': 'a turn is issued this far before its influence radius begins',
    'goal_radius_m': 'stop is issued within this distance of the goal along the route',
    'snap_distance_m': 'an end inside an obstacle moves to free space within this distance, else is rejected',
    'centre_clearance_m': 'floor-plan paths are pulled off the walls up to this clearance, as the training routes '
                          '(an elastic band; 0: the A* path along the inflation edge)',
    'gps_access_max_m': 'a gps: place farther than this from the walking graph is rejected',
    'exit_reach_m': 'an Exit counts as passed within this distance of it along the route',
    'progress_window_m': 'progress is searched this far ahead only, so a parallel path cannot capture it',
    'off_route_distance_m': 'farther than this from the route on a floor plan counts as off route',
    'off_route_distance_gps_m': 'farther than this from the route on the GPS layer counts as off route',
    'off_route_updates': 'this many off-route poses in a row ask for a replan',
    'turn_round_deg': 'left / right towards the route when it lies farther than this off the heading (180: never)',
    'turn_round_done_deg': 'and until it lies within this of the heading again',
    'turn_round_lookahead_m': 'the route point that heading is measured to lies this far ahead of the progress',
}

# The planner node's own parameters (besides the PlannerConfig fields): default, description, range.
NODE_PARAMETERS: dict[str, tuple[Any, str, float | None, float | None]] = {
    'site': ('', 'path to the site bundle (folder or site.yaml)', None, None),
    'start': ('', 'start place (MAP_ID:X,Y or gps:LAT,LON) used until a localisation pose arrives', None, None),
    'robot_radius_m': (0.35, 'inflation of the floor plans for planning', 0.0, 2.0),
    'intention_rate_hz': (10.0, 'rate of intention/dlm and intention/lpe', 0.5, 100.0),
    'status_rate_hz': (1.0, 'rate of ~/status', 0.1, 10.0),
    'lpe_size_px': (112, 'LPE image side in pixels', 16, 1024),
    'lpe_width_m': (20.0, 'LPE image side in metres', 2.0, 200.0),
    'past_path_length_m': (30.0, 'how much of the walked path the LPE draws in red', 0.0, 1000.0),
    'learn_edge_weights': (True, 'fold the odometry length of each Exit-to-Exit walk into the site\'s edge weights',
                           None, None),
    'replan_min_interval_s': (2.0, 'at least this long between two replans caused by leaving the route', 0.0, 60.0),
}


def load_params_files(paths: list, overrides: dict[str, Any] | None = None, where: str = '') -> PlannerConfig:
    """PlannerConfig the planner node would run with from ROS parameter files (`/**: ros__parameters:`, node-only
    keys ignored): ROS merges them in order, then the launch overrides; none gives the defaults."""
    from intentionnet_common.config import load_ros_parameters

    values: dict[str, Any] = {}
    for path in paths:
        values.update(load_ros_parameters(path))
    values.update(overrides or {})
    return PlannerConfig.from_mapping({k: v for k, v in values.items() if k not in NODE_PARAMETERS},
                                      where or ', '.join(map(str, paths)) or 'planner parameters')
