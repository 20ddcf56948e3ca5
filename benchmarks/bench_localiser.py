"""Localiser speed: odometry and GPS updates per second, against the bare work they cannot avoid.

Baselines measured in the same run: composing the same odometry poses onto an anchor with
Pose2D alone (odometry updates), and pyproj's WGS84 -> UTM transform of the same fixes alone
(GPS updates). The odometry is the real Nav2 TurtleBot run in ../shared/data/bags.
Run: python benchmarks/bench_localiser.py [--json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from pyproj import Transformer

from intentionnet_common.geometry import Pose2D
from intentionnet_localiser.bag_reader import read_poses
from intentionnet_localiser.gps import GpsFix
from intentionnet_localiser.localiser import Localiser

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT.parent / 'shared' / 'data' / 'bags' / 'nav2_turtlebot.mcap'
FIXES = 20_000


def best_of(function, repeats: int = 5) -> float:
    """Best wall time of a few runs, in seconds."""
    best = float('inf')
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def bench_odometry() -> dict[str, float]:
    """The bag's 2,639 odometry messages through the localiser vs plain SE(2) composition."""
    odometry = read_poses(BAG, '/odom')
    anchor = Pose2D(1.0, 2.0, 0.3)

    def localiser_replay() -> None:
        localiser = Localiser()
        localiser.update_odometry(*odometry[0])
        localiser.anchor('nav2_map', anchor, std_m=0.1)
        for stamp, pose in odometry[1:]:
            localiser.update_odometry(stamp, pose)
            localiser.pose  # noqa: B018 - the node reads the pose after every message

    def bare_composition() -> None:
        to_map = anchor.compose(odometry[0][1].inverse())
        for _, pose in odometry[1:]:
            to_map.compose(pose)

    localiser_s, bare_s = best_of(localiser_replay), best_of(bare_composition)
    count = len(odometry) - 1
    return {'odometry_messages': count, 'localiser_us_per_odometry': 1e6 * localiser_s / count,
            'bare_compose_us_per_odometry': 1e6 * bare_s / count, 'odometry_ratio': localiser_s / bare_s}


def bench_gps() -> dict[str, float]:
    """Good fixes in GPS mode (grading, blending, heading) vs the UTM projection alone."""
    to_latlon = Transformer.from_crs(32616, 4326, always_xy=True)
    fixes = []
    for index in range(FIXES):
        lon, lat = to_latlon.transform(446_000.0 + 1.2 * index, 4_656_000.0)
        fixes.append(GpsFix(float(index), lat, lon, 0, 0.5))

    def localiser_fixes() -> None:
        localiser = Localiser()
        localiser.update_odometry(0.0, Pose2D(0.0, 0.0, 0.0))
        localiser.anchor('utm', Pose2D(446_000.0, 4_656_000.0, 0.0), std_m=1.0)
        for fix in fixes:
            localiser.update_odometry(fix.stamp + 0.5, Pose2D(1.2 * fix.stamp, 0.0, 0.0))
            localiser.update_gps(fix)

    projector = Transformer.from_crs(4326, 32616, always_xy=True)

    def projection_only() -> None:
        for fix in fixes:
            projector.transform(fix.longitude, fix.latitude)

    localiser_s, bare_s = best_of(localiser_fixes, 3), best_of(projection_only, 3)
    return {'fixes': FIXES, 'localiser_us_per_fix_and_odometry': 1e6 * localiser_s / FIXES,
            'pyproj_us_per_fix': 1e6 * bare_s / FIXES, 'gps_ratio': localiser_s / bare_s}


def main() -> int:
    """Print the figures (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--json', action='store_true', help='print the figures as one JSON object')
    args = parser.parse_args()
    results = {**bench_odometry(), **bench_gps()}
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        for key, value in results.items():
            print(f'{key:36s} {value:12.2f}' if isinstance(value, float) else f'{key:36s} {value:12d}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
