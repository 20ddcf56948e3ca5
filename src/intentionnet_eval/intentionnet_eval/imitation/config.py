"""Settings of data generation, DAgger and closed-loop evaluation: defaults here, config/imitation.yaml overrides."""

from __future__ import annotations

import copy
from dataclasses import asdict
from pathlib import Path
from typing import Any

from intentionnet_common.config import ConfigError, load_yaml, merge_config
from intentionnet_eval.imitation.expert import DartConfig, ExpertConfig
from intentionnet_eval.intervention import InterventionPolicy
from intentionnet_localiser.scan_matcher import ScanMatchConfig

_RULE = InterventionPolicy()

EPISODE_DEFAULTS: dict[str, Any] = {
    'dart_scale': 1.0,
    'expert_block_s': 2.0,
    'min_speed_mps': 0.25,
    'time_slack_s': 30.0,
    'stop_hold_s': 1.5,
    'arrival_hold_s': 10.0,             # reached within goal_tolerance_m: the run ends at most this later
    'goal_radius_m': 1.0,               # standing this near the goal (the expert stops within it)
    'stuck_time_s': _RULE.stuck_time_s,
    'lost_time_s': 30.0,                # as the demo's operator (config/demo.yaml): no 2 m closer in 30 s is lost
    'lost_progress_m': _RULE.lost_progress_m,
    'lost_resume_ahead_m': _RULE.lost_resume_ahead_m,
    'goal_tolerance_m': _RULE.goal_tolerance_m,   # this near the goal, in sight of it, is reached
    'off_path_m': 2.0,
    'replan': True,
    'replan_interval_s': 2.0,
    'rejoin_ahead_m': 5.0,
    'tight_arc_radius_m': 0.0,          # as config/controller.yaml's: the node turns tighter arcs on the spot
    'turn_round_radps': 0.0,            # as config/controller.yaml's: the node turns round on the spot at this rate
    'mirror_average': False,            # as config/controller.yaml's: a policy's command averaged with its mirror's
    'record_lpe': False,
    'lpe_size_px': 64,
    'lpe_width_m': 20.0,
    'scan_match_period_s': 0.1,         # localisation scan: the scan is matched on the map this often
    'expert_follows': 'truth',          # truth | estimate: the pose the expert follows the route from (walls are
                                        # always avoided at the truth); estimate: the believed pose the tracker and
                                        # LPE are drawn at, so its labels follow the route the LPE image shows
}

DEFAULTS: dict[str, Any] = {
    'sim': {'image_width': 64, 'image_height': 64},
    'episode': EPISODE_DEFAULTS,
    'expert': asdict(ExpertConfig()),
    'dart': asdict(DartConfig()),
    'scan_matching': asdict(ScanMatchConfig()),     # localisation scan: odometry corrected on the map's walls
    'planner': {},                                  # PlannerConfig overrides (intentions, tracking)
    'routes': {
        'min_clearance_m': 0.5,                     # routes keep to cells this far from walls ...
        'floorplan_min_clearance_m': 0.4,           # ... real floor plans have narrower doors
        'train': {'min_length_m': 30.0, 'max_length_m': 90.0, 'min_turns': 1},
        'eval': {'min_length_m': 100.0, 'max_length_m': 300.0, 'min_turns': 3},
        'eval_floorplan': {'min_length_m': 30.0, 'max_length_m': 150.0, 'min_turns': 2},
    },
    'generate': {'workers': 2, 'seed': 0, 'localisation': 'truth'},
    'evaluate': {'worlds': 'heldout', 'episodes_per_world': 1, 'localisation': 'odometry', 'seed': 7},
    'dagger': {
        'worlds': 'train:40@5000',
        'fresh_worlds': True,                       # every round re-seeds the procedural worlds (new layouts)
        'rounds': 2,
        'episodes_per_round': 16,
        'expert_share': [0.5, 0.2],                 # per round: share of time the expert drives (beta)
        'eval_worlds': 'validation',
        'eval_episodes_per_world': 1,
        'localisation': 'truth',                    # what the collecting episodes' tracker and LPE are fed
    },
    'controller': {},                               # the controller's training config (model/training/dataset)
}


LOCALISATIONS = ('truth', 'odometry', 'scan')   # scan: odometry re-anchored by matching the scan on the map
EXPERT_FOLLOWS = ('truth', 'estimate')   # episode.expert_follows: the pose the expert follows the route from
FREE_FORM = {'planner': 'PlannerConfig overrides, checked by the planner',
             'controller': 'the controller training config, checked by intentionnet train'}


def load_imitation_config(path: str | Path | None) -> dict[str, Any]:
    """Defaults overlaid with a YAML file; unknown keys or wrong types are errors naming the file and key."""
    if path is None:
        return copy.deepcopy(DEFAULTS)
    overrides = load_yaml(path)
    free_form = {key: overrides.pop(key, {}) for key in FREE_FORM}
    merged = merge_config({k: v for k, v in DEFAULTS.items() if k not in FREE_FORM}, overrides, str(path))
    for key, value in free_form.items():
        if not isinstance(value, dict):
            raise ConfigError(f'{path}: "{key}" must be a mapping ({FREE_FORM[key]})')
        merged[key] = value
    for section in ('generate', 'evaluate', 'dagger'):
        localisation = merged[section]['localisation']
        if localisation not in LOCALISATIONS:
            raise ConfigError(f'{path}: "{section}.localisation" must be one of {", ".join(LOCALISATIONS)}, '
                              f'got {localisation!r}')
    if merged['episode']['expert_follows'] not in EXPERT_FOLLOWS:
        raise ConfigError(f'{path}: "episode.expert_follows" must be truth or estimate, '
                          f'got {merged["episode"]["expert_follows"]!r}')
    shares = merged['dagger']['expert_share']
    if not (isinstance(shares, list) and all(0.0 <= float(b) <= 1.0 for b in shares)):
        raise ConfigError(f'{path}: "dagger.expert_share" must be a list of numbers in [0, 1]')
    return merged


def default_config_path() -> Path | None:
    """config/imitation.yaml of the repository, when run from a checkout."""
    path = Path(__file__).resolve().parents[4] / 'config' / 'imitation.yaml'
    return path if path.is_file() else None

