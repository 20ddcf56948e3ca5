"""`intentionnet map`: check, render and build site bundles (import floor plans, regenerate the demo campus)."""

from __future__ import annotations

import argparse
import json
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `map` and its subcommands to the intentionnet tool."""
    parser = subparsers.add_parser('map', help='check, render and build map-lite site bundles',
                                   description='Map-lite site bundles: OSM walking graph + floor plans + Exits.')
    commands = parser.add_subparsers(dest='map_command', metavar='SUBCOMMAND', required=True)

    check = commands.add_parser('check', help='validate a site bundle and list every problem',
                                description='Load SITE (a folder or its site.yaml) and report every problem; '
                                            'exit 0 when the bundle is usable, 1 when not.')
    check.add_argument('site', help='site folder or site.yaml')
    check.add_argument('--json', action='store_true', help='print the result as JSON')
    check.add_argument('--no-cache', action='store_true', help='rebuild derived data instead of reading .cache/')
    check.add_argument('--robot-radius', type=float, default=None, help='inflation radius in metres (default 0.35)')
    check.set_defaults(func=run_check)

    render = commands.add_parser('render', help='draw the site like the paper\'s figure 5',
                                 description='Draw the GPS layer, the floor plans (placed by their outdoors Exits '
                                             'or beside), the Exits and the intra-map / inter-map / inter-layer edges.')
    render.add_argument('site', help='site folder or site.yaml')
    render.add_argument('--out', required=True, help='PNG file to write')
    render.add_argument('--dpi', type=int, default=150, help='resolution of the PNG')
    render.set_defaults(func=run_render)

    imp = commands.add_parser('import-floorplan', help='binarise a floor-plan picture into a map_server map',
                              description='White (or nearly white) pixels become free; coloured rooms, walls and '
                                          'text become occupied; transparent pixels unknown. Writes NAME.yaml and '
                                          'NAME.pgm into --out.')
    imp.add_argument('image', help='floor-plan picture (PNG, JPG, PGM; RGBA allowed)')
    imp.add_argument('--scale-points', required=True, metavar='X1,Y1,X2,Y2,METRES',
                     help='two pixels (x right, y down) and their real distance in metres: sets the resolution')
    imp.add_argument('--out', required=True, help='folder to write NAME.yaml + NAME.pgm into')
    imp.add_argument('--name', default=None, help='base name of the files (default: the image name)')
    imp.add_argument('--threshold', type=float, default=0.9,
                     help='a pixel is free when every colour channel is at least this bright (0-1, default 0.9)')
    imp.add_argument('--min-free-area', type=float, default=1.0, metavar='M2',
                     help='free specks smaller than this (inside icons and letters) become occupied (default 1.0)')
    imp.add_argument('--outside-unknown', action='store_true',
                     help='free space touching the picture border (the paper around the building) becomes unknown')
    imp.add_argument('--json', action='store_true', help='print the result as JSON')
    imp.set_defaults(func=run_import)

    demo = commands.add_parser('make-demo', help='regenerate the shipped demo site (maps/demo_campus)',
                               description='Draw the demo campus: its OSM extract, three floor plans and site.yaml.')
    demo.add_argument('--out', default='maps/demo_campus', help='site folder to (re)write')
    demo.set_defaults(func=run_make_demo)


def run_check(args: argparse.Namespace) -> int:
    """Exit 0 for a usable bundle, 1 with every problem listed."""
    from intentionnet_planner.maplite.site import DEFAULT_ROBOT_RADIUS_M, SiteError, load_site

    radius = DEFAULT_ROBOT_RADIUS_M if args.robot_radius is None else args.robot_radius
    try:
        site = load_site(args.site, robot_radius=radius, use_cache=not args.no_cache)
    except SiteError as exc:
        result = {'site': args.site, 'ok': False, 'problems': exc.problems}
    else:
        result = {'site': args.site, 'ok': True, 'problems': [], 'summary': _summary(site)}
    if args.json:
        print(json.dumps(result, indent=2))
    elif result['ok']:
        s = result['summary']
        print(f'OK {s["name"]}: {s["local_maps"]} floor plans, {s["exits"]} Exits, {s["edges"]} connectivity edges '
              f'({s["edge_kinds"]}), GPS layer {s["gps_nodes"]} nodes / {s["gps_edges"]} edges, '
              f'placed in UTM: {", ".join(s["placed_maps"]) or "none"}')
    else:
        print(f'{args.site}: {len(result["problems"])} problem(s):', file=sys.stderr)
        for problem in result['problems']:
            print(f'  - {problem}', file=sys.stderr)
    return 0 if result['ok'] else 1


def _summary(site) -> dict:
    """Counts a person checks at a glance."""
    kinds: dict[str, int] = {}
    for _, _, data in site.connectivity.edges(data=True):
        kinds[data['kind']] = kinds.get(data['kind'], 0) + 1
    gps = site.gps_layer
    return {'name': site.name, 'local_maps': len(site.local_maps), 'exits': len(site.exits),
            'edges': site.connectivity.number_of_edges(), 'edge_kinds': kinds,
            'gps_nodes': gps.graph.number_of_nodes() if gps else 0,
            'gps_edges': gps.graph.number_of_edges() if gps else 0,
            'crs': gps.crs if gps else None, 'placed_maps': sorted(m for m in site.local_maps if site.map_to_utm(m))}


def run_render(args: argparse.Namespace) -> int:
    """Write the site picture."""
    from intentionnet_planner.maplite.render import render_site
    from intentionnet_planner.maplite.site import SiteError, load_site

    try:
        site = load_site(args.site)
    except SiteError as exc:
        print(str(exc), file=sys.stderr)
        return 1
    print(render_site(site, args.out, dpi=args.dpi))
    return 0


def run_import(args: argparse.Namespace) -> int:
    """Binarise a floor plan and write the map_server files."""
    from intentionnet_planner.maplite.floorplan_import import ScalePoints, import_floor_plan
    from intentionnet_planner.maplite.occupancy import MapFileError, load_map_yaml

    try:
        scale = ScalePoints.parse(args.scale_points)
        path = import_floor_plan(args.image, scale, args.out, args.name, args.threshold, args.min_free_area,
                                 args.outside_unknown)
    except (ValueError, MapFileError) as exc:
        print(f'import-floorplan: {exc}', file=sys.stderr)
        return 1
    grid = load_map_yaml(path, robot_radius=0.0)
    result = {'map': str(path), 'resolution': scale.resolution, 'width_m': grid.width_m, 'height_m': grid.height_m,
              'free_fraction': float(grid.free.mean())}
    print(json.dumps(result) if args.json else
          f'{path}: {grid.width_m:.1f} x {grid.height_m:.1f} m at {scale.resolution:.4f} m/px, '
          f'{100 * result["free_fraction"]:.1f}% free')
    return 0


def run_make_demo(args: argparse.Namespace) -> int:
    """Regenerate the demo campus and check it."""
    from intentionnet_planner.maplite.demo_campus import make_demo
    from intentionnet_planner.maplite.site import load_site

    out = make_demo(args.out)
    site = load_site(out)
    print(f'{out}: site {site.name} with {len(site.local_maps)} floor plans and {len(site.exits)} Exits')
    return 0
