#!/usr/bin/env python3
"""Simulator speed: steps per second with three cameras on the demo campus and on the Willow Garage floor plan,
as a real-time factor at 10 Hz, against a baseline measured in the same run (the same robot and cameras in an
empty 20 x 12 m room), plus the time to build each world (a world per episode for training).

Usage: python benchmarks/bench_sim.py [--steps 300] [--size 112] [--json]
(run with the workspace sourced, e.g. via `./intentionnet` or `source install/setup.bash`). Goal: >= 100 steps/s
per core with three 112x112 cameras (MUJOCO_GL=egl, Mesa's software renderer on one thread: LP_NUM_THREADS=1
unless set).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

os.environ.setdefault('MUJOCO_GL', 'egl')
os.environ.setdefault('LP_NUM_THREADS', '1')  # Mesa's software rasteriser on one thread: a per-core figure

import numpy as np
from tqdm import tqdm

from intentionnet_bridge.sim import SimWorld, SpotSim
from intentionnet_bridge.sim_backend import roomiest_pose
from intentionnet_common.geometry import Pose2D
from intentionnet_planner.maplite import OccupancyMap, load_map_yaml, load_site

ROOT = Path(__file__).resolve().parents[1]
WILLOW = ROOT.parent / 'shared/data/occupancy/willow_navigation_stage/willow-full-0.05.yaml'
CONTROL_HZ = 10.0


def empty_room() -> OccupancyMap:
    """The baseline world: four walls, nothing else."""
    free = np.ones((120, 200), bool)
    free[:2], free[-2:], free[:, :2], free[:, -2:] = False, False, False, False
    return OccupancyMap('room', 0.1, (0.0, 0.0), free, np.zeros_like(free))


def measure(name: str, build, layer: str | None, start: Pose2D | None, steps: int, size: int) -> dict:
    """Build a world, then time step + render of three cameras while the robot wanders (turning at walls)."""
    started = time.perf_counter()
    world = build()
    build_s = time.perf_counter() - started
    sim = SpotSim(world, {'image_width': size, 'image_height': size})
    layer = layer or next(iter(world.layers))
    sim.reset(layer, start or roomiest_pose(sim, layer))
    sim.render()
    step_only, total, collided = 0.0, 0.0, False
    for index in tqdm(range(steps), desc=name, leave=False):
        t0 = time.perf_counter()
        collided = sim.step(1.0, 0.8 if collided else 0.1 * math.sin(index / 20)).collision
        t1 = time.perf_counter()
        sim.render()
        step_only += t1 - t0
        total += time.perf_counter() - t0
    sim.close()
    steps_per_s = steps / total
    return {'world': name, 'build_s': round(build_s, 3), 'vertices': int(world.model.nmeshvert),
            'steps_per_s': round(steps_per_s, 1), 'step_ms_without_cameras': round(1e3 * step_only / steps, 3),
            'real_time_factor_at_10hz': round(steps_per_s / CONTROL_HZ, 1)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--steps', type=int, default=300, help='steps per world (default 300)')
    parser.add_argument('--size', type=int, default=112, help='camera image side in pixels (default 112)')
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    args = parser.parse_args()
    site = ROOT / 'maps' / 'demo_campus'
    results = [
        measure('baseline empty room', lambda: SimWorld.from_grid(empty_room()), None, None, args.steps, args.size),
        measure('demo campus (lab_l1)', lambda: SimWorld.from_site(load_site(site)), 'lab_l1',
                Pose2D(29.25, 20.0, 0.0), args.steps, args.size),
        measure('willow-full-0.05', lambda: SimWorld.from_grid(load_map_yaml(WILLOW)), None, None, args.steps,
                args.size),
    ]
    baseline = results[0]['steps_per_s']
    for result in results:
        result['ratio_to_baseline'] = round(result['steps_per_s'] / baseline, 2)
        result['meets_100_steps_per_s'] = result['steps_per_s'] >= 100.0
    load = os.getloadavg()[0]
    if args.json:
        print(json.dumps({'cameras': 3, 'image_size': args.size, 'render_threads': os.environ['LP_NUM_THREADS'],
                          'load_average_1min': load, 'results': results}, indent=2))
        return 0
    print(f'three {args.size}x{args.size} cameras, {args.steps} steps per world, LP_NUM_THREADS='
          f'{os.environ["LP_NUM_THREADS"]}, 1-min load average {load:.1f} on {os.cpu_count()} cores')
    print(f'{"world":24} {"build s":>8} {"vertices":>9} {"steps/s":>8} {"RTF@10Hz":>9} {"no-cam ms":>10} {"ratio":>6}')
    for r in results:
        print(f'{r["world"]:24} {r["build_s"]:8.2f} {r["vertices"]:9d} {r["steps_per_s"]:8.1f} '
              f'{r["real_time_factor_at_10hz"]:9.1f} {r["step_ms_without_cameras"]:10.3f} '
              f'{r["ratio_to_baseline"]:6.2f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
