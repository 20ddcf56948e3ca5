"""`intentionnet generate`: the expert drives procedural worlds in parallel and its episodes become MCAP bags."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from intentionnet_eval.imitation.config import LOCALISATIONS


def register(subparsers) -> None:
    """Add the `generate` subcommand."""
    parser = subparsers.add_parser(
        'generate', help='record expert demonstrations in simulation as MCAP bags',
        description='Run the simulated teleoperator (pure pursuit with DART noise, intentions from the planner\'s '
                    'tracker) on procedural or given worlds, in parallel processes, and record every episode as '
                    'an MCAP bag with the topics of real teleoperation. `intentionnet dataset build DIR/*/` '
                    'turns them into a training set.')
    parser.add_argument('--worlds', default='train:20',
                        help='comma-separated: KIND:N[@SEED] (corridors, offices, halls, footpaths, mixed, parks), '
                             'train:N[@SEED] (kinds in turn), floorplans[:N] (real floor plans of buildings '
                             'outside the evaluation sets), validation[:N], heldout[:N], or a map_server YAML '
                             '(default: train:20)')
    parser.add_argument('--episodes', type=int, required=True, help='episodes to record (spread over the worlds)')
    parser.add_argument('--out', type=Path, required=True, help='folder for the episode bags and generate.json')
    add_common_arguments(parser)
    parser.add_argument('--dart-scale', type=float, default=None,
                        help='scale of the DART noise on executed commands (0: none; default from the config)')
    parser.add_argument('--routes', choices=('train', 'eval'), default='train',
                        help='route lengths from the config section routes.train (default) or routes.eval')
    parser.add_argument('--localisation', choices=LOCALISATIONS, default=None,
                        help='what the recorded intention tracker and LPE image are fed: the true pose (an '
                             'operator pressing buttons), drifting odometry (the robot on its own) or odometry '
                             'corrected by matching the scan on the map (scan); the expert drives on the truth either '
                             'way (default: the config\'s generate.localisation, truth)')
    parser.set_defaults(func=run)


def add_common_arguments(parser: argparse.ArgumentParser, seed_help: str | None = None) -> None:
    """Options every imitation command shares; with seed_help, --seed takes several seeds."""
    parser.add_argument('--config', type=Path, default=None, help='imitation config (default: config/imitation.yaml)')
    parser.add_argument('--workers', type=int, default=None, help='parallel processes (default from the config)')
    if seed_help is None:
        parser.add_argument('--seed', type=int, default=None, help='base random seed (default from the config)')
    else:
        parser.add_argument('--seed', type=int, nargs='+', default=None, metavar='SEED', help=seed_help)
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')


def load_config(args) -> dict[str, Any]:
    """The imitation config named on the command line, or the repository's."""
    from intentionnet_eval.imitation.config import default_config_path, load_imitation_config

    return load_imitation_config(args.config or default_config_path())


def run(args) -> int:
    """Record the episodes and write DIR/generate.json."""
    from intentionnet_common.config import ConfigError
    from intentionnet_eval.imitation.worlds import WorldError, parse_world_spec

    try:
        config = load_config(args)
        sources = parse_world_spec(args.worlds)
    except (ConfigError, WorldError) as exc:
        print(f'generate: {exc}', file=sys.stderr)
        return 2
    if args.episodes < 1:
        print('generate: --episodes must be at least 1', file=sys.stderr)
        return 2
    seed = config['generate']['seed'] if args.seed is None else args.seed
    workers = args.workers or config['generate']['workers']
    dart = config['episode']['dart_scale'] if args.dart_scale is None else args.dart_scale
    localisation = args.localisation or config['generate']['localisation']
    summary = generate(sources, args.episodes, args.out, config, seed, workers, dart, args.routes,
                       progress=not args.no_progress, localisation=localisation)
    print(json.dumps(summary, indent=2) if args.json else describe(summary))
    return report_failures('generate', summary, args.out / 'generate.json')


def report_failures(command: str, summary: dict[str, Any], manifest: Path) -> int:
    """Name every failed episode on stderr; 1 if there were any (their tracebacks are in the manifest), else 0."""
    for line in summary['failed']:
        print(f'{command}: {line}', file=sys.stderr)
    if summary['failed']:
        print(f'{command}: {len(summary["failed"])} episode(s) failed and were not recorded; tracebacks in '
              f'{manifest}', file=sys.stderr)
    return 1 if summary['failed'] else 0


def generate(sources, episodes: int, out_dir: Path, config: dict[str, Any], seed: int, workers: int,
             dart_scale: float, route_kind: str = 'train', progress: bool = True,
             localisation: str = 'truth') -> dict[str, Any]:
    """Run `episodes` expert episodes over the worlds, record them under out_dir; returns the summary."""
    from intentionnet_eval.imitation.runner import Job, run_jobs

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    jobs = [Job(index=i, source=sources[i % len(sources)], route_kind=route_kind, seed=seed, config=config,
                driver='expert', dart_scale=dart_scale, localisation=localisation, out_dir=str(out_dir))
            for i in range(episodes)]
    results = sorted(run_jobs(jobs, workers, 'generate', progress, keep_going=True), key=lambda r: r['index'])
    summary, manifest = summarise_run(results)
    summary.update(worlds=sorted({r['world'] for r in results}), dart_scale=dart_scale, seed=seed,
                   localisation=localisation, expert_follows=config['episode']['expert_follows'])
    write_json(out_dir / 'generate.json', {'summary': summary, **manifest})
    return summary


def summarise_run(results: list[dict[str, Any]]) -> tuple[dict[str, Any], dict[str, list[dict[str, Any]]]]:
    """The summary of a keep-going run (its `failed` lines name each failed episode) and the manifest's lists:
    `episodes` that ran and `failed` records with their tracebacks."""
    from intentionnet_eval.imitation.runner import failure_message, split_failures

    episodes, failed = split_failures(results)
    summary = summarise_episodes(episodes)
    summary['failed'] = [failure_message(record) for record in failed]
    return summary, {'episodes': episodes, 'failed': failed}


def summarise_episodes(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Totals over episodes: count, frames, hours, kilometres, intention mix, expert success."""
    words: dict[str, int] = {}
    for result in results:
        for word, count in result['intentions'].items():
            words[word] = words.get(word, 0) + count
    frames = sum(words.values())
    return {
        'episodes': len(results),
        'frames': frames,
        'hours': round(sum(r['sim_time_s'] for r in results) / 3600.0, 3),
        'km': round(sum(r['driven_m'] for r in results) / 1000.0, 3),
        'intention_share': {w: round(c / max(frames, 1), 3) for w, c in sorted(words.items())},
        'success_rate': round(sum(r['success'] for r in results) / max(len(results), 1), 3),
        'interventions': sum(r['interventions'] for r in results),
        'wall_time_s': round(sum(r['wall_time_s'] for r in results), 1),
    }


def describe(summary: dict[str, Any]) -> str:
    """A short human-readable summary."""
    mix = ', '.join(f'{w} {share:.0%}' for w, share in summary['intention_share'].items())
    failed = f'; {len(summary["failed"])} failed' if summary.get('failed') else ''
    return (f'{summary["episodes"]} episodes, {summary["frames"]} frames, {summary["hours"]:.2f} h, '
            f'{summary["km"]:.2f} km; intentions: {mix}; expert success {summary["success_rate"]:.0%}, '
            f'{summary["interventions"]} interventions{failed}')


def write_json(path: Path, data: Any) -> None:
    """Write JSON atomically (temp file, then rename), making its folder if needed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f'.{path.name}.tmp')
    tmp.write_text(json.dumps(data, indent=2))
    tmp.replace(path)
