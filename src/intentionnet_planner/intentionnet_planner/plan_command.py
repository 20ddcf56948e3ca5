"""`intentionnet plan`: a route between two places of a site, with its Exits and DLM intentions."""

from __future__ import annotations

import argparse
import json
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `plan` to the intentionnet tool."""
    parser = subparsers.add_parser(
        'plan', help='plan a route on a site and list its intentions',
        description='Plan from --start to --goal on SITE (a folder or its site.yaml): A* on floor plans to their '
                    'Exits, Dijkstra over the Exit graph and the OSM walking graph, then the DLM intentions '
                    '(left / right at the RDP control points, forward elsewhere, stop at the goal). '
                    'A place is MAP_ID:X,Y (metres on that floor plan) or gps:LAT,LON. Exit 1 when there is no '
                    'route (unreachable goal, goal in a wall beyond snap_distance_m, unknown map).')
    parser.add_argument('site', help='site folder or site.yaml')
    parser.add_argument('--start', required=True, metavar='PLACE', help='MAP_ID:X,Y or gps:LAT,LON')
    parser.add_argument('--goal', required=True, metavar='PLACE', help='MAP_ID:X,Y or gps:LAT,LON')
    parser.add_argument('--json', action='store_true', help='print the route as JSON (length, layers, Exits, '
                                                             'polylines, intentions)')
    parser.add_argument('--png', metavar='FILE', help='draw the route and its intentions on the site')
    parser.add_argument('--config', metavar='YAML', help='ROS parameter file with planner settings '
                                                          '(default: built-in defaults, see config/planner.yaml)')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Print the route (text or JSON); 1 with a clear message when there is none."""
    from intentionnet_common.config import ConfigError
    from intentionnet_planner.maplite import SiteError, load_site, parse_place
    from intentionnet_planner.search.config import load_params_files
    from intentionnet_planner.search.route_planner import plan_route

    try:
        config = load_params_files([args.config] if args.config else [])
        site = load_site(args.site)
        start, goal = parse_place(site, args.start), parse_place(site, args.goal)
        route = plan_route(site, start, goal, config)
    except (SiteError, ConfigError, ValueError) as exc:  # PlanningError is a ValueError
        print(f'error: {exc}', file=sys.stderr)
        return 1
    if args.png:
        from intentionnet_planner.search.route_figure import render_route

        render_route(site, route, args.png)
    if args.json:
        request = {'site': site.name, 'start_place': args.start, 'goal_place': args.goal}
        print(json.dumps({**request, **route.to_json()}, indent=1))
    else:
        print_route(route)
    return 0


def print_route(route) -> None:
    """A short human-readable account of the route."""
    print(f'{route.length_m:.1f} m through {" > ".join(route.layers)}')
    if route.exits:
        print(f'Exits: {" > ".join(route.exits)}')
    print('intentions:')
    for intention in route.intentions:
        print(f'  {intention.s:7.1f} m  {intention.word:<7} at {intention.layer}:{intention.position[0]:.1f},'
              f'{intention.position[1]:.1f}  (radius {intention.radius:.1f} m)')
