"""`intentionnet evaluate-policy`: closed-loop runs of checkpoints and of the expert on the same held-out routes."""

from __future__ import annotations

import json
import sys
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

from intentionnet_eval.imitation.config import LOCALISATIONS, default_config_path
from intentionnet_eval.imitation.generate_command import add_common_arguments, load_config, write_json
from intentionnet_eval.imitation.report_settings import (
    check_same_settings,
    controller_settings,
    evaluation_settings,
    report_seed,
    route_seeds,
    settings_digest,
)
from intentionnet_eval.statistics import paired_difference, rate_interval, success_interval

EXPERT = 'expert'
BASELINES = ('dwa', 'pid')


def register(subparsers) -> None:
    """Add the `evaluate-policy` subcommand."""
    parser = subparsers.add_parser(
        'evaluate-policy', help='closed-loop evaluation of learned controllers and the expert in simulation',
        description='Drive held-out routes (100-300 m, 3+ turns; shorter on the real floor plans) with each '
                    'checkpoint through load_policy, intentions from the planner\'s tracker on drifting odometry, '
                    'and with the expert on the same routes. A collision, 5 s stuck or 30 s without getting 2 m '
                    'closer to the goal (lost; config episode section) is an intervention: the robot is put back '
                    'on the route; within 2 m of the goal and in sight of it is reached (goal_tolerance_m), as '
                    'in the demo. Reports success rate, interventions per 100 m, collisions '
                    'and mean jerk, with 95 % intervals (Wilson for success, a bootstrap over routes for the '
                    'rate), and every later checkpoint against the first route by route (paired bootstrap): '
                    'a dozen routes rarely tell two checkpoints apart.')
    parser.add_argument('--checkpoint', action='append', default=[], type=Path, metavar='FILE',
                        help='a controller checkpoint (repeatable)')
    parser.add_argument('--baseline', action='append', default=[], choices=BASELINES,
                        help='also drive the same routes with a classical baseline following the route from the '
                             'believed pose (repeatable)')
    parser.add_argument('--baselines-config', type=Path, default=None,
                        help='baseline parameters (default: config/baselines.yaml beside the imitation config)')
    parser.add_argument('--no-expert', action='store_true', help='do not run the expert on the same routes')
    parser.add_argument('--worlds', default=None, help='world spec (default from the config: heldout)')
    parser.add_argument('--episodes-per-world', type=int, default=None, help='routes per world (default: config)')
    parser.add_argument('--localisation', choices=LOCALISATIONS, default=None,
                        help='what the intention tracker and LPE are fed: the true pose, drifting odometry, or '
                             'odometry re-anchored by matching the scan on the map (scan) (default from the config: '
                             'odometry)')
    parser.add_argument('--out', type=Path, default=None,
                        help='write the report as JSON here, a PNG beside it and, if there were any, '
                             'REPORT_interventions.png: close-ups of the interventions (map, approach, route)')
    parser.add_argument('--against', metavar='REPORT.json[:NAME]', default=None,
                        help='compare every checkpoint with controller NAME (default: its first checkpoint) of an '
                             'earlier --out report of the same worlds, routes and settings, instead of driving it '
                             'again (the evaluation is deterministic)')
    add_common_arguments(parser, seed_help='route seeds (default from the config); several are driven as one '
                                           'evaluation and pooled into one report, routes numbered seed after seed '
                                           '(the held-out figures of models/*.md are --seed 7 8 9 10)')
    parser.set_defaults(func=run)


def run(args) -> int:
    """Evaluate, print the table (or JSON), write the report."""
    from intentionnet_common.config import ConfigError
    from intentionnet_controller.checkpoint import CheckpointError, trained_intention_rule
    from intentionnet_eval.imitation.runner import EpisodeError
    from intentionnet_eval.imitation.worlds import WorldError, parse_world_spec
    from intentionnet_planner.search.config import PlannerConfig

    try:
        config = load_config(args)
        settings = config['evaluate']
        sources = parse_world_spec(args.worlds or settings['worlds'])
    except (ConfigError, WorldError) as exc:
        print(f'evaluate-policy: {exc}', file=sys.stderr)
        return 2
    missing = [str(p) for p in args.checkpoint if not p.is_file()]
    if missing:
        print(f'evaluate-policy: checkpoint not found: {", ".join(missing)}', file=sys.stderr)
        return 2
    episodes_per_world = args.episodes_per_world or settings['episodes_per_world']
    seed = route_seeds(settings['seed'] if args.seed is None else args.seed)
    if len(set(seed)) < len(seed):
        print(f'evaluate-policy: --seed {" ".join(map(str, seed))} names a seed twice', file=sys.stderr)
        return 2
    localisation = args.localisation or settings['localisation']
    try:
        planner = PlannerConfig.from_mapping(config['planner'], 'planner')
        for path in args.checkpoint:
            planner.check_trained_rule(trained_intention_rule(path), str(path))
        earlier = (earlier_controller(args.against, evaluation_settings(sources, episodes_per_world, seed,
                                                                        localisation, config))
                   if args.against else None)
    except (ConfigError, CheckpointError) as exc:   # a broken checkpoint, one trained under another rule, a report
        print(f'evaluate-policy: {exc}', file=sys.stderr)
        return 2
    controllers: dict[str, str | tuple[str, str] | None] = {} if args.no_expert else {EXPERT: None}
    suffix = ' (mirror-averaged)' if controller_settings(config)['mirror_average'] else ''
    controllers.update({f'{path.stem if path.stem not in controllers else str(path)}{suffix}': str(path)
                        for path in args.checkpoint})
    if args.baseline:
        baselines = args.baselines_config or Path(args.config or default_config_path()).with_name('baselines.yaml')
        if not baselines.is_file():
            print(f'evaluate-policy: baseline parameters not found: {baselines}', file=sys.stderr)
            return 2
        controllers.update({method: (method, str(baselines)) for method in dict.fromkeys(args.baseline)})
    if not controllers:
        print('evaluate-policy: nothing to evaluate (give --checkpoint or drop --no-expert)', file=sys.stderr)
        return 2
    partial = args.out.with_suffix('.partial.json') if args.out else None
    try:
        report = evaluate(controllers, sources, episodes_per_world, config, seed,
                          args.workers or config['generate']['workers'], localisation, progress=not args.no_progress,
                          on_controller=(lambda so_far: write_json(partial, so_far)) if partial else None)
    except EpisodeError as exc:   # a table missing a route would look better or worse than it is
        print(f'evaluate-policy: {exc}', file=sys.stderr)
        return 1
    if earlier is not None:
        put_first(report, *earlier)
        report['comparisons'] = compare_checkpoints(report, [earlier[0]] + [
            n for n, c in controllers.items() if isinstance(c, str)])
    if args.out:
        write_json(args.out, report)
        plot_report(report, args.out.with_suffix('.png'))
        plot_close_ups(report, sources, args.out.with_name(f'{args.out.stem}_interventions.png'))
        partial.unlink(missing_ok=True)
    print(json.dumps(report['controllers'], indent=2) if args.json else table(report))
    return 0


def evaluate(controllers: dict[str, str | tuple[str, str] | None], sources, episodes_per_world: int,
             config: dict[str, Any], seed: int | tuple[int, ...], workers: int, localisation: str,
             progress: bool = True, on_controller: Callable[[dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """Run every controller on the same routes (route i of world w is drawn from (seed, index)).

    Several seeds are pooled: seed p's routes are those of a run with that seed alone, numbered after the p
    seeds before it, so reports pair route by route. A controller is None (the expert), a checkpoint path, or
    (method, baselines YAML) for a classical baseline. `on_controller` gets the report so far after each one:
    an hour of driving is not lost to a stop."""
    from intentionnet_eval.imitation.runner import Job, run_jobs

    seeds = route_seeds(seed)
    per_seed = len(sources) * episodes_per_world
    settings = evaluation_settings(sources, episodes_per_world, seed, localisation, config)
    report: dict[str, Any] = {'localisation': localisation, 'seed': report_seed(seeds),
                              'episodes_per_world': episodes_per_world,
                              'worlds': [s.name for s in sources], 'settings_sha256': settings_digest(settings),
                              'settings': settings, 'controllers': {}, 'episodes': {}}
    for name, controller in controllers.items():
        baseline = controller if isinstance(controller, tuple) else None
        driver = 'expert' if controller is None else 'baseline' if baseline else 'policy'
        jobs = [Job(index=w * episodes_per_world + k, source=source, route_kind='eval', seed=s, config=config,
                    driver=driver, dart_scale=0.0, localisation=localisation,
                    policy_path=None if baseline else controller, baseline=baseline, fixed_appearance=True)
                for s in seeds for w, source in enumerate(sources) for k in range(episodes_per_world)]
        results = [{**r, 'index': seeds.index(r['seed']) * per_seed + r['index']}
                   for r in run_jobs(jobs, workers, f'evaluate {name}', progress)]
        results.sort(key=lambda r: r['index'])
        how_run = controller_settings(config) if driver == 'policy' else {}
        report['controllers'][name] = {**aggregate(results), **how_run}
        report['episodes'][name] = results
        if on_controller is not None:
            on_controller(report)
    report['comparisons'] = compare_checkpoints(report, [n for n, c in controllers.items() if isinstance(c, str)])
    return report


def earlier_controller(spec: str, settings: dict[str, Any]) -> tuple[str, dict[str, Any], list[dict[str, Any]]]:
    """(label, table row, episodes) of controller NAME in REPORT.json[:NAME], if it drove these very routes."""
    from intentionnet_common.config import ConfigError

    path_text, colon, name = spec.rpartition(':')
    if not (colon and path_text.endswith('.json')):
        path_text, name = spec, ''
    path = Path(path_text)
    try:
        earlier = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ConfigError(f'--against {spec}: cannot read the report ({exc})') from exc
    added = check_same_settings(spec, earlier, settings)
    if added:
        print(f'evaluate-policy: --against {spec}: settings added since the report, taken at their defaults: '
              f'{", ".join(added)}', file=sys.stderr)
    name = name or next((n for n in earlier['controllers'] if n not in (EXPERT, *BASELINES)), '')
    if name not in earlier['controllers']:
        raise ConfigError(f'--against {spec}: no controller "{name}" in {path} '
                          f'(it holds: {", ".join(earlier["controllers"])})')
    return f'{name} ({path.name})', earlier['controllers'][name], earlier['episodes'][name]


def put_first(report: dict[str, Any], label: str, row: dict[str, Any], episodes: list[dict[str, Any]]) -> None:
    """An earlier report's controller as the report's first row, the one every checkpoint is compared with."""
    report['controllers'] = {label: row, **report['controllers']}
    report['episodes'] = {label: episodes, **report['episodes']}


def compare_checkpoints(report: dict[str, Any], checkpoints: list[str]) -> dict[str, dict[str, Any]]:
    """Every later checkpoint against the first, route by route (differences: later minus first)."""
    if len(checkpoints) < 2:
        return {}
    first = checkpoints[0]
    return {f'{name} - {first}': paired_difference(report['episodes'][first], report['episodes'][name])
            for name in checkpoints[1:]}


def aggregate(results: list[dict[str, Any]]) -> dict[str, Any]:
    """The table row: success, interventions per 100 m of route, collisions, jerk, speed, drift."""
    n = max(len(results), 1)
    route_m = sum(r['route_length_m'] for r in results)
    drifts = [r['final_drift_m'] for r in results if r['final_drift_m'] is not None]
    sim_time = sum(r['sim_time_s'] for r in results)
    successes = sum(r['success'] for r in results)
    rate_ci = rate_interval([r['interventions'] for r in results], [r['route_length_m'] for r in results])
    return {
        'episodes': len(results),
        'success_rate': round(successes / n, 3),
        'success_rate_ci95': [round(x, 3) for x in success_interval(successes, len(results))],
        'reached_goal_rate': round(sum(r['reached_goal'] for r in results) / n, 3),
        'interventions': sum(r['interventions'] for r in results),
        'interventions_per_100m': round(100.0 * sum(r['interventions'] for r in results) / max(route_m, 1e-6), 3),
        'interventions_per_100m_ci95': [round(x, 3) for x in rate_ci],
        'collisions': sum(r['collisions'] for r in results),
        'mean_jerk': round(sum(r['mean_jerk'] for r in results) / n, 3),
        'mean_speed_mps': round(sum(r['driven_m'] for r in results) / max(sim_time, 1e-6), 3),
        'route_km': round(route_m / 1000.0, 3),
        'mean_final_drift_m': round(sum(drifts) / len(drifts), 3) if drifts else None,
        **intervention_breakdown([e for r in results for e in r.get('interventions_log', [])]),
    }


def intervention_breakdown(events: list[dict[str, Any]]) -> dict[str, dict[str, int]]:
    """Interventions counted by cause (wall, the kind of furniture hit, or stuck) and by the word being followed."""
    return {'interventions_by_cause': dict(Counter(e['kind'] for e in events).most_common()),
            'interventions_by_word': dict(Counter(e['word'] for e in events).most_common())}


def table(report: dict[str, Any]) -> str:
    """A plain-text table, one row per controller, names in full (an earlier report's carries its file name)."""
    seeds = route_seeds(report.get('seed', ()))   # a report may name no seed (a hand-made one, as in the tests)
    width = max(24, 1 + max(map(len, report['controllers']), default=0))
    routes = len(report['worlds']) * report['episodes_per_world']
    pooled = f' x {len(seeds)} seeds ({routes * len(seeds)} routes)' if len(seeds) > 1 else ''
    lines = [f'{len(report["worlds"])} worlds x {report["episodes_per_world"]} routes{pooled}, intentions from '
             f'{report["localisation"]}; [95 % intervals]',
             f'{"controller":<{width}}{"success":>16}{"interv/100m":>20}{"collisions":>12}{"jerk":>8}{"m/s":>7}'
             f'{"km":>7}']
    for name, row in report['controllers'].items():
        success, rate = with_intervals(row)
        lines.append(f'{name:<{width}}{success:>16}{rate:>20}{row["collisions"]:>12d}{row["mean_jerk"]:>8.2f}'
                     f'{row["mean_speed_mps"]:>7.2f}{row["route_km"]:>7.2f}')
    for pair, change in report.get('comparisons', {}).items():
        low, high = change['success_points_ci95']
        rate_low, rate_high = change['interventions_per_100m_ci95']
        lines.append(f'{pair} on the same {change["routes"]} routes: success {change["success_points"]:+.0f} points '
                     f'[{low:+.0f}, {high:+.0f}], interventions per 100 m {change["interventions_per_100m"]:+.2f} '
                     f'[{rate_low:+.2f}, {rate_high:+.2f}]')
    for name, row in report['controllers'].items():
        if row.get('interventions'):
            causes = ', '.join(f'{k} {v}' for k, v in row['interventions_by_cause'].items())
            words = ', '.join(f'{k} {v}' for k, v in row['interventions_by_word'].items())
            lines.append(f'{name}: interventions by cause: {causes}; by word: {words}')
    return '\n'.join(lines)


def with_intervals(row: dict[str, Any]) -> tuple[str, str]:
    """'33% [14%-61%]' and '1.16 [0.55-1.83]' for a table row (no interval for rows evaluated before there were)."""
    success, rate = f'{row["success_rate"]:.0%}', f'{row["interventions_per_100m"]:.2f}'
    if 'success_rate_ci95' in row:
        (low, high), (rate_low, rate_high) = row['success_rate_ci95'], row['interventions_per_100m_ci95']
        success, rate = f'{success} [{low:.0%}-{high:.0%}]', f'{rate} [{rate_low:.2f}-{rate_high:.2f}]'
    return success, rate


def plot_close_ups(report: dict[str, Any], sources, path: Path) -> None:
    """The interventions' close-ups (intervention_plot), each world loaded once; no file when there were none."""
    from functools import cache

    from intentionnet_bridge.sim.world import WORLD_DEFAULTS
    from intentionnet_eval.imitation.intervention_plot import plot_interventions
    from intentionnet_eval.imitation.worlds import load_world

    by_name = {source.name: source for source in sources}

    @cache
    def maps_of(name: str):
        world = load_world(by_name[name])
        return world.grid, world.planning_grid

    robot = WORLD_DEFAULTS['robot']
    plot_interventions(report, maps_of, path, (robot['length_m'], robot['width_m']))


def plot_report(report: dict[str, Any], path: Path) -> None:
    """Interventions per 100 m on every world, one bar group per controller."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    worlds = report['worlds']
    names = list(report['controllers'])
    fig, ax = plt.subplots(figsize=(max(6.0, 0.6 * len(worlds) * max(len(names), 1)), 4.0))
    width = 0.8 / max(len(names), 1)
    for i, name in enumerate(names):
        per_world = {w: [] for w in worlds}
        for episode in report['episodes'][name]:
            per_world[episode['world']].append(episode['interventions_per_100m'])
        values = [float(np.mean(per_world[w])) if per_world[w] else 0.0 for w in worlds]
        success = report['controllers'][name]['success_rate']
        ax.bar(np.arange(len(worlds)) + i * width, values, width, label=f'{name} (success {success:.0%})')
    ax.set_xticks(np.arange(len(worlds)) + 0.4 - width / 2, worlds, rotation=40, ha='right', fontsize=8)
    ax.set_ylabel('interventions per 100 m')
    seeds = ' '.join(map(str, route_seeds(report['seed'])))
    ax.set_title(f'closed loop, {report["episodes_per_world"]} route(s) per world, seed {seeds}, '
                 f'intentions from {report["localisation"]}')
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = path.with_name(f'.{path.stem}.tmp.png')
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    tmp.replace(path)
