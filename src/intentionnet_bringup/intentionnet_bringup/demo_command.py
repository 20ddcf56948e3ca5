"""`intentionnet demo` (simulated Spot, the main job) and `intentionnet navigate` (the real Spot)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

DEMO_CONFIG = 'config/demo.yaml'


def register_demo(subparsers: argparse._SubParsersAction) -> None:
    """Add `demo`."""
    demo = subparsers.add_parser(
        'demo', help='drive the simulated Spot across the demo campus (the main job)',
        description='Starts the whole stack with the MuJoCo Spot, sends a goal, shows live progress and writes '
                    'a report (report.png, metrics.json, a bag of the run) in runs/. Default: the demo campus '
                    'route down the stairs, through the linkway and outdoors to the other building.')
    demo.add_argument('--route', choices=('short', 'default', 'long'), default='default',
                      help='a preset route of the demo campus (default: default)')
    demo.add_argument('--site', help='another site bundle (a world is built from it); needs --start and --goal')
    demo.add_argument('--start', metavar='PLACE', help='start place, MAP_ID:X,Y or gps:LAT,LON')
    demo.add_argument('--goal', metavar='PLACE', help='goal place, MAP_ID:X,Y or gps:LAT,LON')
    demo.add_argument('--controller', choices=('decision', 'dwa', 'pid'), default='decision',
                      help='the learned DECISION controller or a classical baseline (default: decision)')
    demo.add_argument('--checkpoint', metavar='FILE',
                      help='a learned controller other than the shipped DECISION (config/demo.yaml): another '
                           'DECISION checkpoint, or models/lpe_sim.pt for the LPE-steered one')
    demo.add_argument('--rtf', type=float, help='real-time factor of the simulation (default from config/demo.yaml)')
    demo.add_argument('--seed', type=int, default=0, help='seed of the world appearance and the sensor noise')
    demo.add_argument('--json', action='store_true', help='print the metrics as JSON at the end')
    demo.set_defaults(func=run_demo)


def register_navigate(subparsers: argparse._SubParsersAction) -> None:
    """Add `navigate`."""
    navigate = subparsers.add_parser(
        'navigate', help='run the stack on a real robot to a goal',
        description='The same stack on the real Spot (bridge backend spot). The robot must be localised: give '
                    '--start, or send an initial pose from RViz (initialpose).')
    navigate.add_argument('--profile', default='spot', help='profile in config/profiles (default: spot)')
    navigate.add_argument('--site', required=True, help='site bundle folder')
    navigate.add_argument('--goal', required=True, metavar='PLACE', help='MAP_ID:X,Y or gps:LAT,LON')
    navigate.add_argument('--start', metavar='PLACE', help='where the robot stands now (else wait for initialpose)')
    navigate.add_argument('--start-yaw', type=float, default=0.0, help='heading at --start in radians')
    navigate.add_argument('--json', action='store_true', help='print the metrics as JSON at the end')
    navigate.set_defaults(func=run_navigate)


def run_demo(args: argparse.Namespace) -> int:
    """Resolve the route, then run the simulated stack."""
    from intentionnet_bringup.test_command import workspace_root
    from intentionnet_common.config import load_yaml
    root = workspace_root()
    config = load_yaml(root / DEMO_CONFIG)
    if args.site and not (args.start and args.goal):
        print('intentionnet demo: --site needs --start and --goal', file=sys.stderr)
        return 2
    route = config['routes'][args.route]
    site_path = Path(args.site) if args.site else root / config['site']
    start, goal = args.start or route['start'], args.goal or route['goal']
    overrides = {'bridge': {'site': str(site_path.resolve()), 'seed': args.seed,
                            'real_time_factor': args.rtf or config['real_time_factor']}}
    if args.checkpoint:
        config['controllers']['decision']['parameters']['checkpoint'] = str(Path(args.checkpoint).resolve())
    return run_stack(root, root / 'config' / 'profiles' / 'sim.yaml', site_path, start, None, goal, overrides,
                     config, controller=args.controller, simulated=True, as_json=args.json,
                     label=f'demo-{args.route if not args.site else Path(args.site).name}')


def run_navigate(args: argparse.Namespace) -> int:
    """Run the real-robot profile."""
    from intentionnet_bringup.test_command import workspace_root
    from intentionnet_common.config import load_yaml
    root = workspace_root()
    config = load_yaml(root / DEMO_CONFIG)
    return run_stack(root, root / 'config' / 'profiles' / f'{args.profile}.yaml', Path(args.site), args.start,
                     args.start_yaw, args.goal, {}, config, controller='decision', simulated=False,
                     as_json=args.json, label=f'navigate-{Path(args.site).name}')


def run_stack(root: Path, profile_path: Path, site_path: Path, start_text: str | None, start_yaw: float | None,
              goal_text: str, overrides: dict[str, dict[str, Any]], config: dict[str, Any], controller: str,
              simulated: bool, as_json: bool, label: str) -> int:
    """Plan to check the goal, start the stack, drive, stop it in order, write the report."""
    from intentionnet_bringup.drive import Goal, drive, write_results
    from intentionnet_bringup.profile import load_profile
    from intentionnet_bringup.session import StackError, StackSession, new_run_dir
    from intentionnet_bringup.stack_monitor import StackMonitor
    from intentionnet_common.config import ConfigError
    from intentionnet_eval.intervention import InterventionPolicy
    from intentionnet_planner.maplite import SiteError, load_site, parse_place
    from intentionnet_planner.search import PlanningError, plan_route
    try:
        site = load_site(site_path)
        goal = parse_place(site, goal_text)
        start = parse_place(site, start_text) if start_text else None
        route = plan_route(site, start, goal) if start else None
        profile = load_profile(profile_path, root)
        choice = config['controllers'][controller]
        _select_controller(profile, choice, root)
        described = _describe_controller(controller, choice)
    except (SiteError, ConfigError, PlanningError, ValueError, KeyError) as exc:
        print(f'intentionnet: {exc}', file=sys.stderr)
        return 1
    run_dir = new_run_dir(root, label)
    yaw = start_yaw if start_yaw is not None else (_initial_heading(route) if route else 0.0)
    overrides = _node_overrides(overrides, site, site_path, start, yaw, run_dir, profile)
    sim_timeout = route.length_m / config['min_average_speed_mps'] + config['timeout_margin_s'] if route else math.inf
    info = sys.stderr if as_json else sys.stdout
    print(f'run folder: {run_dir}', file=info)
    if route:
        print(f'route: {route.length_m:.0f} m through {" -> ".join(_layers(route))}; {len(route.intentions)} '
              f'intentions; controller {described}; timeout {sim_timeout:.0f} s simulated', file=info)
    policy = InterventionPolicy.from_mapping(config)
    try:
        with StackSession(profile, run_dir, overrides) as session:
            monitor = StackMonitor(session.node, policy, intervene=simulated)
            outcome = drive(session, monitor, Goal(goal.layer, goal.x, goal.y, policy.goal_tolerance_m),
                            sim_timeout, use_truth=simulated, site=site)
    except (StackError, RuntimeError) as exc:
        print(f'\nintentionnet: the stack failed: {exc}\nlogs: {run_dir / "logs"}', file=sys.stderr)
        return 1
    print(file=sys.stderr)
    metrics = write_results(run_dir, site, monitor, outcome,
                            {'controller': controller, 'checkpoint': _checkpoint_name(choice),
                             'route_length_m': route.length_m if route else None,
                             'clean_shutdown': session.clean, 'run_dir': str(run_dir)},
                            title=f'{label}: {outcome.reason}')
    print(json.dumps(metrics, indent=2) if as_json else _summary(metrics, run_dir))
    return 0 if outcome.success and session.clean else 1


def _select_controller(profile, choice: dict[str, Any], root: Path) -> None:
    """Swap the profile's `controller` node for the chosen one (DECISION or a baseline)."""
    spec = profile.node('controller')
    spec.package, spec.executable = choice['package'], choice['executable']
    spec.params = [root / p for p in choice.get('params', [])]
    spec.parameters = {**spec.parameters, **choice.get('parameters', {})}
    checkpoint = spec.parameters.get('checkpoint')
    if checkpoint:
        path = Path(checkpoint) if Path(checkpoint).is_absolute() else root / checkpoint
        if not path.is_file():
            raise ValueError(f'checkpoint {path} does not exist (config/demo.yaml: controllers, or --checkpoint)')
        spec.parameters['checkpoint'] = str(path)
        _check_trained_rule(path, profile)


def _checkpoint_name(choice: dict[str, Any]) -> str | None:
    """The file name of the checkpoint a learned controller drives (None for a baseline)."""
    checkpoint = choice.get('parameters', {}).get('checkpoint')
    return Path(checkpoint).name if checkpoint else None


def _describe_controller(name: str, choice: dict[str, Any]) -> str:
    """The controller node and, for a learned one, which checkpoint drives it (an LPE file runs in the same node)."""
    checkpoint = _checkpoint_name(choice)
    return f'{name} ({checkpoint})' if checkpoint else name


def _check_trained_rule(checkpoint: Path, profile) -> None:
    """The stack's planner issues the DLM rule the checkpoint was trained under (ConfigError naming both if not)."""
    from intentionnet_controller.checkpoint import trained_intention_rule
    from intentionnet_planner.search.config import PlannerConfig, load_params_files

    planner = next((spec for spec in profile.nodes if spec.name == 'planner'), None)
    if planner is None:
        return
    overrides = {k: v for k, v in planner.parameters.items() if k in PlannerConfig().to_dict()}
    config = load_params_files(list(planner.params), overrides, f'{profile.name}: planner')
    config.check_trained_rule(trained_intention_rule(checkpoint), str(checkpoint))


def _node_overrides(overrides: dict[str, dict[str, Any]], site, site_path: Path, start, yaw: float,
                    run_dir: Path, profile) -> dict[str, dict[str, Any]]:
    """Parameters only this run knows: where the robot starts, the site, the bag folder."""
    names = {n.name for n in profile.nodes}
    result = {name: dict(values) for name, values in overrides.items() if name in names}
    site_abs = str(site_path.resolve())
    if start is not None:
        if 'bridge' in names and 'site' in result.get('bridge', {}):
            result['bridge']['start'] = f'{start.layer}:{start.x},{start.y},{yaw}'
        result.setdefault('localiser', {}).update(
            {'initial_layer': start.layer, 'initial_x': start.x, 'initial_y': start.y, 'initial_yaw': yaw})
    if site.projection is not None:
        result.setdefault('localiser', {})['utm_epsg'] = int(site.projection.crs.split(':')[1])
    result.setdefault('localiser', {})['site_bundle'] = site_abs
    result.setdefault('planner', {})['site'] = site_abs
    if 'recorder' in names:
        result.setdefault('recorder', {})['output'] = str(run_dir / 'bag')
    return result


def _initial_heading(route) -> float:
    """Face along the first metre of the route, as an operator would place the robot."""
    for segment in route.segments:
        points = segment.polyline
        for point in points[1:]:
            dx, dy = point[0] - points[0][0], point[1] - points[0][1]
            if math.hypot(dx, dy) > 0.5:
                return math.atan2(dy, dx)
    return 0.0


def _layers(route) -> list[str]:
    """Layers of the route in order, without repeats."""
    layers: list[str] = []
    for segment in route.segments:
        if not layers or layers[-1] != segment.layer:
            layers.append(segment.layer)
    return layers


def _summary(metrics: dict[str, Any], run_dir: Path) -> str:
    """The closing lines for a person."""
    verdict = 'SUCCESS' if metrics['success'] else 'FAILURE'
    drift = metrics['final_drift_m']
    return (f'{verdict}: {metrics["reason"]}\n'
            f'  time {metrics["execution_time_s"]:.1f} s, path {metrics["path_length_m"]:.1f} m, '
            f'interventions {metrics["interventions"]}, collisions {metrics["collisions"]}, '
            f'mean jerk {metrics["mean_jerk"]:.3f}, final drift {"-" if drift is None else f"{drift:.2f} m"}\n'
            f'  report {run_dir / "report.png"}\n  metrics {run_dir / "metrics.json"}\n  bag {run_dir / "bag"}')
