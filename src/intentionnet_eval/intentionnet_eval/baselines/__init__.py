"""Classical low-level controllers the paper compares against: a PID path tracker and DWA (pure modules)."""

from intentionnet_eval.baselines.config import BaselineConfig, load_baseline_config, make_baseline
from intentionnet_eval.baselines.dwa import DWAController
from intentionnet_eval.baselines.path import PathFollower
from intentionnet_eval.baselines.pid import PIDTracker

__all__ = ['BaselineConfig', 'DWAController', 'PIDTracker', 'PathFollower', 'load_baseline_config', 'make_baseline']
