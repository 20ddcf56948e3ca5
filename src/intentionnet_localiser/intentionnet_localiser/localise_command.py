"""`intentionnet localise`: a recorded run's odometry and GPS through the localiser, offline."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `localise` to the intentionnet tool."""
    parser = subparsers.add_parser(
        'localise', help='replay a bag through the localiser and report the track',
        description='Feed the odometry and GPS fixes of a recorded bag (MCAP or sqlite3) through the localiser '
                    '(odometry composed onto the start place, GPS used outdoors in layer utm when the fixes are '
                    'good) and report the distance per mode, the end pose and the dropped messages.')
    parser.add_argument('bag', help='bag folder or .mcap file')
    parser.add_argument('--start', required=True, metavar='LAYER:X,Y[,YAW]',
                        help='where the run starts: a local map id or `utm` (easting, northing), metres and rad')
    parser.add_argument('--odom-topic', default='/odom', help='nav_msgs/Odometry topic (default /odom)')
    parser.add_argument('--gps-topic', default='/gps/fix', help='sensor_msgs/NavSatFix topic (default /gps/fix)')
    parser.add_argument('--config', metavar='YAML', help='ROS parameter file (default: the built-in defaults, '
                                                          'see config/localiser.yaml)')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    parser.add_argument('--png', metavar='FILE', help='draw the track, coloured by mode, one panel per layer')
    parser.set_defaults(func=run)


def parse_start(text: str) -> tuple[str, float, float, float]:
    """`LAYER:X,Y` or `LAYER:X,Y,YAW` -> (layer, x, y, yaw)."""
    layer, _, numbers = text.partition(':')
    try:
        values = [float(v) for v in numbers.split(',')]
    except ValueError:
        values = []
    if not layer or len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
        raise ValueError(f'--start: expected LAYER:X,Y or LAYER:X,Y,YAW, got {text!r}')
    return layer, values[0], values[1], values[2] if len(values) == 3 else 0.0


def load_parameters(path: str | None) -> dict:
    """The node's parameter defaults overlaid with a `/**: ros__parameters:` file (unknown keys are errors)."""
    from intentionnet_common.config import ConfigError, load_yaml, merge_config
    from intentionnet_localiser.localiser_node import PARAMS

    defaults = {name: spec.default for name, spec in PARAMS.items()}
    if path is None:
        return defaults
    data = load_yaml(path)
    overrides = next((section.get('ros__parameters') for section in data.values()
                      if isinstance(section, dict) and 'ros__parameters' in section), None)
    if not isinstance(overrides, dict):
        raise ConfigError(f'{path}: expected `<node or /**>: ros__parameters:` with a mapping')
    return merge_config(defaults, overrides, str(path))


def run(args: argparse.Namespace) -> int:
    """Replay, then print the summary (text or JSON); 1 with a clear message on bad input."""
    from intentionnet_common.geometry import Pose2D
    from intentionnet_localiser.bag_reader import read_fixes, read_poses
    from intentionnet_localiser.localiser import Localiser, config_from_parameters
    from intentionnet_localiser.replay import replay, summarise

    try:
        layer, x, y, yaw = parse_start(args.start)
        localiser = Localiser(config_from_parameters(load_parameters(args.config)))
        odometry = read_poses(args.bag, args.odom_topic)
        fixes = read_fixes(args.bag, args.gps_topic)
    except (ValueError, OSError) as exc:  # ConfigError is a ValueError
        print(f'error: {exc}', file=sys.stderr)
        return 1
    localiser.anchor(layer, Pose2D(x, y, yaw), std_m=1.0)
    track = replay(localiser, odometry, fixes)
    summary = {'bag': str(args.bag), 'odometry_messages': len(odometry), 'fixes': len(fixes),
               **summarise(track, localiser)}
    if args.png:
        draw_track(track, args.png)
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        print_summary(summary)
    return 0


def print_summary(summary: dict) -> None:
    """A few lines a person reads."""
    modes = ', '.join(f'{mode} {metres:.1f} m' for mode, metres in summary['distance_by_mode_m'].items())
    print(f'{summary["distance_m"]:.1f} m in {summary["duration_s"]:.1f} s ({modes or "no motion"}) '
          f'through {" > ".join(summary["layers"]) or "no layer"}')
    end = summary['end']
    if end:
        print(f'end: {end["layer"]}:{end["x"]:.2f},{end["y"]:.2f} yaw {end["yaw"]:.3f} rad ({end["mode"]}), '
              f'sigma {summary["position_std_m"]:.2f} m')
    dropped = {k: v for k, v in summary['counters'].items() if v and k != 'anchors'}
    print(f'odometry {summary["odometry_messages"]}, fixes {summary["fixes"]}; '
          + (', '.join(f'{k} {v}' for k, v in dropped.items()) or 'nothing dropped or rejected'))


def draw_track(track, path: str) -> None:
    """The track per layer, odometry grey and GPS green; written to a temporary file, then renamed."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    layers = list(dict.fromkeys(point.layer for point in track)) or ['none']
    figure, axes = plt.subplots(1, len(layers), figsize=(6 * len(layers), 5), squeeze=False)
    for axis, layer in zip(axes[0], layers, strict=True):
        for mode, colour in (('odometry', 'tab:gray'), ('gps', 'tab:green')):
            points = [p.pose for p in track if p.layer == layer and p.mode == mode]
            axis.plot([p.x for p in points], [p.y for p in points], '.', ms=2, color=colour, label=mode)
        axis.set(title=f'layer {layer}', xlabel='x / easting (m)', ylabel='y / northing (m)', aspect='equal')
        axis.legend(loc='best')
    target = Path(path)
    handle, temporary = tempfile.mkstemp(suffix='.png', dir=target.parent if str(target.parent) else '.')
    os.close(handle)
    figure.savefig(temporary, dpi=110, bbox_inches='tight')
    plt.close(figure)
    os.replace(temporary, target)
