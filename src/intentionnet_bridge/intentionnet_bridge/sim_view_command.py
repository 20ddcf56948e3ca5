"""`intentionnet sim-view`: what the simulated Spot's three cameras see at a pose, as a PNG, with its sensors."""

from __future__ import annotations

import argparse
import json
import math
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `sim-view` to the intentionnet tool."""
    parser = subparsers.add_parser(
        'sim-view', help='render the simulated cameras at a pose (check a world or a scenario)',
        description='Build the simulation world of SOURCE (a site folder / site.yaml, or a map_server YAML), put '
                    'the robot at --pose and write the left, center and right camera images side by side to '
                    '--png. Prints the layer, the world pose, the nearest scan range and the GPS fix. Exit 1 '
                    'with the reason when the world cannot be built or the pose collides.')
    parser.add_argument('source', help='site folder or site.yaml, or a floor plan map_server YAML')
    parser.add_argument('--pose', metavar='LAYER:X,Y[,YAW]', default='',
                        help='robot pose (default: the roomiest place of the first layer)')
    parser.add_argument('--scenario', metavar='YAML', default='', help='obstacles and pedestrians')
    parser.add_argument('--seed', type=int, default=0, help='appearance seed (default 0)')
    parser.add_argument('--size', type=int, default=224, help='image side in pixels (default 224)')
    parser.add_argument('--png', metavar='FILE', default='sim_view.png', help='output image (default sim_view.png)')
    parser.add_argument('--json', action='store_true', help='print the readings as JSON')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Render and report; 1 with a clear message on bad input."""
    from pathlib import Path

    import numpy as np
    from PIL import Image

    from intentionnet_bridge.sim_backend import build_sim

    source = Path(args.source)
    is_map = source.suffix in ('.yaml', '.yml') and source.name != 'site.yaml'
    settings = {'site': '' if is_map else str(source), 'map_yaml': str(source) if is_map else '',
                'scenario': args.scenario, 'start': args.pose, 'seed': args.seed, 'dt_s': 0.1,
                'image_width': args.size, 'image_height': args.size, 'gps_datum_lat': math.nan,
                'gps_datum_lon': math.nan}
    try:
        sim = build_sim(settings)
    except (ValueError, OSError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 1
    images = sim.render()
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.concatenate(images, axis=1)).save(args.png)
    layer, pose, _ = sim.ground_truth()
    world, fix, scan = sim.world_pose(), sim.gps_fix(), sim.scan()
    sim.close()
    report = {'layer': layer, 'pose': [pose.x, pose.y, pose.yaw], 'world_pose': [world.x, world.y, world.yaw],
              'nearest_scan_m': float(np.min(scan.ranges)), 'png': args.png,
              'gps': None if fix is None else {'valid': fix.valid, 'latitude': fix.latitude,
                                               'longitude': fix.longitude}}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(f'{layer}: ({pose.x:.2f}, {pose.y:.2f}, {pose.yaw:.2f}); nearest scan {report["nearest_scan_m"]:.2f} m; '
              f'gps {"none" if fix is None else ("fix" if fix.valid else "no fix")}; images in {args.png}')
    return 0
