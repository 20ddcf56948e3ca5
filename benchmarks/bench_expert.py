"""The expert's cost per control step, with its swept-body wall check and without (the baseline, measured in the
same run: the expert before the check), driving training floor-plan routes kinematically (no rendering).

Run: python benchmarks/bench_expert.py [--routes N] [--json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.imitation.config import default_config_path, load_imitation_config
from intentionnet_eval.imitation.expert import ExpertDriver, arc_pose
from intentionnet_eval.imitation.routes import RouteSampler
from intentionnet_eval.imitation.worlds import load_world, training_floorplans

DT_S = 0.1


class UncheckedExpert(ExpertDriver):
    """The expert as it was: pure pursuit, front corners and look-ahead points only."""

    def _clear_of_walls(self, pose: Pose2D, v: float, w: float) -> tuple[float, float]:
        return v, w


def drive(expert: ExpertDriver, start: Pose2D, steps: int) -> tuple[float, int, float]:
    """(seconds per command, commands the check changed, least body clearance) over a kinematic drive."""
    pose, changed, spent, least = start, 0, 0.0, np.inf
    for _ in range(steps):
        began = time.perf_counter()
        v, w = expert.command(pose, DT_S)
        spent += time.perf_counter() - began
        wanted = expert._pursuit(pose)
        changed += int(not np.allclose(wanted, expert._clear_of_walls(pose, *wanted)))
        pose = Pose2D(*arc_pose(pose, v, w, DT_S))
        least = min(least, float(expert._clearance_at(expert._body_points(pose, expert._outline)).min()))
    return spent / steps, changed, least


def main() -> int:
    """Drive the same routes with both experts and print per-step cost, the ratio and the closest shave."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--routes', type=int, default=6, help='routes per floor plan (default 6)')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    args = parser.parse_args()
    config = load_imitation_config(default_config_path())
    bounds = config['routes']['train']
    figures = []
    for source in training_floorplans()[:3]:
        world = load_world(source)
        sampler = RouteSampler(world.planning_grid, config['routes']['floorplan_min_clearance_m'])
        rng = np.random.default_rng(0)
        for _ in range(args.routes):
            route = sampler.sample(rng, bounds['min_length_m'], bounds['max_length_m'], bounds['min_turns'])
            heading = float(np.arctan2(*(route.polyline[1] - route.polyline[0])[::-1]))
            start = Pose2D(float(route.polyline[0, 0]), float(route.polyline[0, 1]), heading)
            steps = int(route.length_m / 0.3 / DT_S)
            checked = drive(ExpertDriver(route.polyline, sampler.clearance_at), start, steps)
            unchecked = drive(UncheckedExpert(route.polyline, sampler.clearance_at), start, steps)
            figures.append({'world': world.name, 'steps': steps, 'checked_ms': 1e3 * checked[0],
                            'unchecked_ms': 1e3 * unchecked[0], 'changed_commands': checked[1],
                            'least_clearance_checked_m': checked[2], 'least_clearance_unchecked_m': unchecked[2]})
    checked_ms = float(np.median([f['checked_ms'] for f in figures]))
    unchecked_ms = float(np.median([f['unchecked_ms'] for f in figures]))
    changed = sum(f['changed_commands'] for f in figures) / sum(f['steps'] for f in figures)
    summary = {'routes': len(figures), 'checked_ms_per_step': round(checked_ms, 3),
               'unchecked_ms_per_step': round(unchecked_ms, 3), 'ratio': round(checked_ms / unchecked_ms, 2),
               'changed_share': round(changed, 4),
               'routes_touching_checked': sum(f['least_clearance_checked_m'] <= 0 for f in figures),
               'routes_touching_unchecked': sum(f['least_clearance_unchecked_m'] <= 0 for f in figures)}
    if args.json:
        print(json.dumps({'summary': summary, 'routes': figures}, indent=2))
    else:
        print(f'{summary["routes"]} floor-plan routes, kinematic: {checked_ms:.3f} ms per command with the body check, '
              f'{unchecked_ms:.3f} ms without (x{summary["ratio"]}); the check changed '
              f'{summary["changed_share"]:.1%} of the commands; routes where the body reached a wall: '
              f'{summary["routes_touching_checked"]} with, {summary["routes_touching_unchecked"]} without')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
