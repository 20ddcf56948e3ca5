"""What every suite shares: drivers by name, worlds, start poses, quick mode, aggregation and saving results."""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.metrics import aggregate
from intentionnet_eval.suites.config import from_root, node_params

LEARNED = ('dlm', 'lpe')
LABELS = {'dlm': 'DLM (DECISION)', 'lpe': 'LPE', 'pid': 'PID', 'dwa': 'DWA'}


class UnavailableError(RuntimeError):
    """A controller cannot run (no checkpoint): its rows say so instead of showing numbers."""


@dataclass
class SuiteContext:
    """One suite invocation: the configuration, the options and where results go."""

    name: str
    config: dict[str, Any]
    root: Path
    seed: int
    quick: bool
    trials: int
    out_dir: Path
    progress: bool = True
    _drivers: dict[str, Any] = field(default_factory=dict)

    def checkpoint(self, name: str) -> Path:
        """The checkpoint file of a learned controller (relative paths from the repository root)."""
        return from_root(self.root, self.config['checkpoints'][name])

    def node_params_file(self) -> Path:
        """The controller node's parameter file the learned controllers are run under (from the repository root)."""
        return from_root(self.root, self.config['controller'])

    def node_param_values(self) -> dict[str, Any]:
        """The controller node's parameters from that file, for the results (they shape the learned rows)."""
        return {'path': str(self.node_params_file()), **node_params(self.node_params_file())}

    def checkpoints(self) -> dict[str, dict[str, str | None]]:
        """Path and SHA-256 of each learned controller's checkpoint (None when missing), for the results."""
        from intentionnet_common.files import file_sha256

        info = {}
        for name in LEARNED:
            path = self.checkpoint(name)
            info[name] = {'path': str(path), 'sha256': file_sha256(path) if path.is_file() else None}
        return info

    def driver(self, name: str):
        """The driver of a controller, built once; UnavailableError when a learned one has no checkpoint."""
        if name in self._drivers:
            return self._drivers[name]
        if name in LEARNED:
            path = self.checkpoint(name)
            if not path.is_file():
                shown = path.relative_to(self.root) if path.is_relative_to(self.root) else path
                raise UnavailableError(f'checkpoint {shown} not found: no {LABELS[name]} numbers')
            from intentionnet_eval.suites.drivers import PolicyDriver

            driver = PolicyDriver(name, path, self.node_params_file(), self.planner_config().intention_rule())
        else:
            from intentionnet_eval.baselines.config import load_baseline_config
            from intentionnet_eval.suites.drivers import BaselineDriver

            driver = BaselineDriver(name, load_baseline_config(from_root(self.root, self.config['baselines'])))
        self._drivers[name] = driver
        return driver

    def trial_settings(self):
        """The trial limits and intervention rule."""
        from intentionnet_eval.suites.closed_loop import TrialSettings

        return TrialSettings(**self.config['trial'])

    def planner_config(self):
        """The planner's own defaults (the suites evaluate the planner as shipped)."""
        from intentionnet_planner.search.config import PlannerConfig

        return PlannerConfig()

    def sim(self, grid, scenario: dict | None, seed: int, sim_overrides: dict | None = None):
        """A simulator on a grid world (walls extruded, scenario obstacles added)."""
        from intentionnet_bridge.sim import SimWorld, SpotSim

        world = SimWorld.from_grid(grid, seed=seed, scenario=scenario)
        return SpotSim(world, {**copy.deepcopy(self.config['sim']), 'seed': seed, **(sim_overrides or {})})

    def max_route_m(self) -> float | None:
        """Quick mode truncates routes to this length."""
        return self.config['quick']['max_route_m'] if self.quick else None


def make_context(name: str, config: dict[str, Any], root: Path, seed: int, quick: bool, trials: int | None,
                 out_dir: Path, progress: bool = True) -> SuiteContext:
    """Apply --quick to the configuration and fix the trial count."""
    config = copy.deepcopy(config)
    section = config[name.replace('-', '_')]
    if quick:
        q = config['quick']
        config['controllers']['tasks'] = q['tasks']
        config['scenarios'].update(corridor_length_m=q['corridor_length_m'],
                                   pedestrian_attempts=q['pedestrian_attempts'], bins=q['bins'])
        config['robustness']['variants'] = q['variants']
        config['long_range']['routes'] = [r for r in config['long_range']['routes'] if r['name'] in q['routes']]
    count = trials or (config['quick']['trials'] if quick else section['trials'])
    return SuiteContext(name, config, root, seed, quick, count, out_dir, progress)


def truncate(polyline: np.ndarray, max_m: float | None) -> np.ndarray:
    """The first `max_m` metres of a polyline (all of it when None)."""
    if max_m is None:
        return polyline
    steps = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(steps)])
    if s[-1] <= max_m:
        return polyline
    keep = int(np.searchsorted(s, max_m))
    fraction = (max_m - s[keep - 1]) / max(steps[keep - 1], 1e-9)
    end = polyline[keep - 1] + (polyline[keep] - polyline[keep - 1]) * fraction
    return np.vstack([polyline[:keep], end])


def start_pose(polyline: np.ndarray, rng: np.random.Generator, jitter: bool) -> Pose2D:
    """The route's first point facing along it; trials after the first start a little off (as a person places it)."""
    ahead = polyline[min(len(polyline) - 1, 5)] - polyline[0]
    heading = math.atan2(ahead[1], ahead[0])
    if not jitter:
        return Pose2D(float(polyline[0, 0]), float(polyline[0, 1]), heading)
    lateral, turn = rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15)
    return Pose2D(float(polyline[0, 0] - math.sin(heading) * lateral),
                  float(polyline[0, 1] + math.cos(heading) * lateral), heading + turn)


def safe_start(sim, layer: str, pose: Pose2D, fallback: Pose2D) -> Pose2D:
    """The jittered start if the body fits there, else the exact one."""
    return pose if sim.collision_at(layer, pose) is None else fallback


def row(group: dict[str, Any], controller: str, results: list | None, reason: str | None = None) -> dict[str, Any]:
    """A table row: the paper's aggregates of the trials, or the reason there are none."""
    if results is None:
        return {**group, 'controller': controller, 'available': False, 'reason': reason}
    metrics = [r.metrics for r in results]
    return {**group, 'controller': controller, 'available': True, **aggregate(metrics),
            'trials_detail': [r.summary() for r in results]}


def run_rows(ctx: SuiteContext, group: dict[str, Any], controllers: list[str],
             trial: Callable[[Any, int], Any], describe: str) -> tuple[list[dict[str, Any]], dict[str, list]]:
    """Every controller's trials of one setting: rows, and the trial results (for plots) by controller."""
    from tqdm import tqdm

    rows, traces = [], {}
    for name in controllers:
        try:
            driver = ctx.driver(name)
        except UnavailableError as exc:
            rows.append(row(group, name, None, str(exc)))
            continue
        results = [trial(driver, index) for index in tqdm(range(ctx.trials), desc=f'{describe} {name}',
                                                          unit='trial', disable=not ctx.progress, leave=False)]
        rows.append(row(group, name, results))
        traces[name] = results
    return rows, traces


def git_commit(root: Path) -> str | None:
    """The repository's commit, so a table can be traced to the code that made it."""
    try:
        out = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=root, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout.strip() or None


def save_results(ctx: SuiteContext, rows: list[dict[str, Any]], markdown: str,
                 figures: dict[str, Any], extra: dict[str, Any] | None = None) -> Path:
    """Write results.json (with the exact configuration and checkpoint hashes), table.md and PNGs, atomically."""
    import matplotlib.pyplot as plt

    ctx.out_dir.parent.mkdir(parents=True, exist_ok=True)
    document = {'suite': ctx.name, 'seed': ctx.seed, 'trials': ctx.trials, 'quick': ctx.quick,
                'git_commit': git_commit(ctx.root), 'checkpoints': ctx.checkpoints(),
                'controller_node_params': ctx.node_param_values(), 'config': ctx.config,
                'rows': rows, **(extra or {})}
    staging = Path(tempfile.mkdtemp(dir=ctx.out_dir.parent, prefix=f'.{ctx.out_dir.name}.'))
    try:
        (staging / 'results.json').write_text(json.dumps(document, indent=1, default=_json_default))
        (staging / 'table.md').write_text(markdown)
        for name, figure in figures.items():
            figure.savefig(staging / f'{name}.png', dpi=110, bbox_inches='tight')
            plt.close(figure)
        if ctx.out_dir.exists():
            shutil.rmtree(ctx.out_dir)
        os.replace(staging, ctx.out_dir)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return ctx.out_dir


def _json_default(value: Any) -> Any:
    """numpy scalars and arrays in JSON."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f'not JSON serialisable: {type(value).__name__}')


def cell(value: float | None, digits: int) -> str:
    """A number for a table cell."""
    return '-' if value is None else f'{value:.{digits}f}'


def markdown_table(header: list[str], lines: list[list[str]]) -> str:
    """A GitHub markdown table."""
    rule = ['---'] * len(header)
    return '\n'.join('| ' + ' | '.join(line) + ' |' for line in [header, rule, *lines]) + '\n'


def unavailable_notes(rows: list[dict[str, Any]]) -> str:
    """One line per controller that could not run, saying why."""
    reasons = sorted({r['reason'] for r in rows if not r['available']})
    return ''.join(f'\n*Not run:* {reason}.\n' for reason in reasons)
