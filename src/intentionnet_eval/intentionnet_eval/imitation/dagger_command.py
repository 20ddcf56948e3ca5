"""`intentionnet dagger`: run the current policy, let the expert label every frame, aggregate, retrain, evaluate.

Round 0 trains on the given demonstrations (unless a checkpoint is given). Each later round drives its own
DAgger worlds (new layouts per round) with a mixture (the expert's own command executed a share `beta` of the time, the
policy's otherwise; the expert's command is always the label), adds the new bags to every earlier
one, rebuilds the dataset and continues training from the previous round's weights. Closed-loop
success on the evaluation worlds is logged after every round; the round that drives best is kept. Going on
from an earlier run's checkpoint reuses that run's evaluation of it when nothing it depends on has changed.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from intentionnet_eval.imitation.config import LOCALISATIONS
from intentionnet_eval.imitation.generate_command import add_common_arguments, load_config, write_json
from intentionnet_eval.imitation.report_settings import controller_settings, evaluation_settings

if TYPE_CHECKING:
    from intentionnet_eval.imitation.worlds import WorldSource


class DaggerError(RuntimeError):
    """A DAgger run cannot go on; the message says which round and why."""


def register(subparsers) -> None:
    """Add the `dagger` subcommand."""
    parser = subparsers.add_parser(
        'dagger', help='DAgger rounds: run the policy, expert labels, aggregate, retrain, evaluate',
        description=__doc__.split('\n\n')[1].replace('\n', ' '))
    parser.add_argument('--data', nargs='+', type=Path, required=True, metavar='DIR',
                        help='demonstration bags (folders of episode bags from `intentionnet generate`, or bags)')
    parser.add_argument('--out', type=Path, required=True, help='run folder (rounds, datasets, checkpoints, log)')
    parser.add_argument('--checkpoint', type=Path, default=None,
                        help='start from this checkpoint instead of training round 0: a run folder\'s last.pt goes on '
                             'with its optimiser, a released one (models/decision_sim.pt) starts '
                             'a new run from its weights')
    parser.add_argument('--first-round', type=int, default=0, metavar='K',
                        help='number of the first round, to go on with an earlier run: round K only evaluates '
                             '--checkpoint (or reuses its run\'s evaluation of it), and later rounds use their own '
                             'worlds, seeds and expert shares')
    parser.add_argument('--rounds', type=int, default=None, help='DAgger rounds after round 0 (default: config)')
    parser.add_argument('--episodes-per-round', type=int, default=None, help='default from the config')
    parser.add_argument('--worlds', default=None,
                        help='worlds the policy drives to collect data (default: config); with dagger.fresh_worlds '
                             'each round shifts their seeds to new layouts')
    parser.add_argument('--eval-worlds', default=None,
                        help='worlds for closed-loop success, on which rounds are compared (default: config, '
                             'validation; the held-out set is for reporting with evaluate-policy)')
    parser.add_argument('--eval-episodes-per-world', type=int, default=None, help='default from the config')
    parser.add_argument('--localisation', choices=LOCALISATIONS, default=None,
                        help='what the collecting episodes\' intention tracker (and LPE image) is fed: the true pose, '
                             'as an operator pressing buttons; drifting odometry, as the robot on its own sees its '
                             'LPE; or odometry corrected by matching the scan on the map (scan) (default: the '
                             'config\'s dagger.localisation, truth); the expert drives on the truth')
    parser.add_argument('--epochs', type=int, default=None,
                        help='training epochs of round 0 (default: the controller config)')
    parser.add_argument('--epochs-per-round', type=int, default=None,
                        help='epochs added in every later round (default: half of round 0\'s)')
    parser.add_argument('--max-minutes', type=float, default=None, help='training time limit per round')
    parser.add_argument('--learning-rate', type=float, default=None,
                        help='rounds that go on from earlier weights train at this rate (default: the saved '
                             'schedule\'s)')
    parser.add_argument('--ema-decay', type=float, default=None,
                        help='rounds that go on from earlier weights save the moving average of the weights (this '
                             'decay per update, e.g. 0.998) as the policy (default: as the run they go on from)')
    add_common_arguments(parser)
    parser.set_defaults(func=run)


def run(args) -> int:
    """Run the rounds and print the per-round closed-loop log."""
    from intentionnet_common.config import ConfigError
    from intentionnet_controller.checkpoint import CheckpointError, trained_intention_rule
    from intentionnet_eval.imitation.runner import EpisodeError
    from intentionnet_eval.imitation.worlds import WorldError, parse_world_spec
    from intentionnet_planner.search.config import PlannerConfig

    try:
        config = load_config(args)
        dagger = config['dagger']
        plan = {
            'rounds': dagger['rounds'] if args.rounds is None else args.rounds,
            'episodes': args.episodes_per_round or dagger['episodes_per_round'],
            'worlds': parse_world_spec(args.worlds or dagger['worlds']),
            'fresh_worlds': dagger['fresh_worlds'],
            'eval_worlds': parse_world_spec(args.eval_worlds or dagger['eval_worlds']),
            'eval_episodes': args.eval_episodes_per_world or dagger['eval_episodes_per_world'],
            'localisation': args.localisation or dagger['localisation'],
            'epochs': args.epochs, 'epochs_per_round': args.epochs_per_round, 'max_minutes': args.max_minutes,
            'learning_rate': args.learning_rate, 'ema_decay': args.ema_decay,
            'seed': config['generate']['seed'] if args.seed is None else args.seed,
            'workers': args.workers or config['generate']['workers'],
        }
        if args.learning_rate is not None and args.learning_rate <= 0:
            raise DaggerError(f'--learning-rate must be positive, got {args.learning_rate}')
        if args.ema_decay is not None and not 0.0 <= args.ema_decay < 1.0:
            raise DaggerError(f'--ema-decay must be in [0, 1), got {args.ema_decay}')
        bags = demonstration_bags(args.data)
        if args.first_round < 0 or (args.first_round and args.checkpoint is None):
            raise DaggerError('--first-round K needs K >= 0, and K > 0 needs the --checkpoint of round K')
        plan['first_round'] = args.first_round
        if args.checkpoint is not None:
            PlannerConfig.from_mapping(config['planner'], 'planner').check_trained_rule(
                trained_intention_rule(args.checkpoint), str(args.checkpoint))
        if any(source.evaluation_only for source in plan['worlds']):
            raise WorldError('DAgger may not drive held-out or validation worlds (they stay unseen for evaluation)')
        log = run_dagger(config, plan, bags, args.out, args.checkpoint, progress=not args.no_progress)
    except (ConfigError, CheckpointError, WorldError, DaggerError) as exc:
        print(f'dagger: {exc}', file=sys.stderr)
        return 2
    except EpisodeError as exc:   # an evaluation episode: the round's table would be missing a route
        print(f'dagger: {exc}', file=sys.stderr)
        return 1
    print(json.dumps(log, indent=2) if args.json else describe(log))
    return 0


def demonstration_bags(paths: list[Path]) -> list[Path]:
    """Bag folders under the given folders (a folder holding metadata.yaml is a bag itself)."""
    bags: list[Path] = []
    for path in paths:
        if (path / 'metadata.yaml').is_file():
            bags.append(path)
        elif path.is_dir():
            bags.extend(sorted(p for p in path.iterdir() if (p / 'metadata.yaml').is_file()))
        else:
            raise DaggerError(f'{path}: not a bag or a folder of bags')
    if not bags:
        raise DaggerError(f'no bags under {", ".join(map(str, paths))}')
    return bags


def run_dagger(config: dict[str, Any], plan: dict[str, Any], bags: list[Path], out_dir: Path,
               checkpoint: Path | None, progress: bool = True) -> dict[str, Any]:
    """All rounds; returns (and keeps writing) OUT/dagger.json."""
    from intentionnet_eval.imitation.evaluate_command import evaluate

    out_dir.mkdir(parents=True, exist_ok=True)
    shares = config['dagger']['expert_share']
    log: dict[str, Any] = {'rounds': [], 'demonstration_bags': len(bags)}
    all_bags = list(bags)
    previous = checkpoint
    first = plan.get('first_round', 0)
    for round_index in range(first, first + plan['rounds'] + 1):
        folder = out_dir / f'round_{round_index}'
        started = time.monotonic()
        entry: dict[str, Any] = {'round': round_index}
        if round_index > first:
            beta = float(shares[min(round_index - 1, len(shares) - 1)]) if shares else 0.0
            collected = collect(config, plan, previous, folder / 'bags', beta, round_index, progress)
            all_bags.extend(sorted(p for p in (folder / 'bags').iterdir() if (p / 'metadata.yaml').is_file()))
            entry.update(expert_share=beta, localisation=plan['localisation'], collected=collected)
        if round_index > first or checkpoint is None:
            previous, training = retrain(config, plan, all_bags, folder, previous, progress)
            entry['training'] = training
        key = evaluation_key(previous, plan, config)
        earlier = earlier_evaluation(previous, key) if round_index == first else None
        if earlier is None:
            label = f'round_{round_index}'
            evaluation = evaluate({label: str(previous)}, plan['eval_worlds'], plan['eval_episodes'], config,
                                  config['evaluate']['seed'], plan['workers'], config['evaluate']['localisation'],
                                  progress)
            write_json(folder / 'evaluation.json', evaluation)   # every episode, with its interventions
            row = evaluation['controllers'][label]
        else:
            row, entry['evaluation_reused_from'] = earlier
        entry.update(checkpoint=str(previous), bags=len(all_bags), closed_loop={f'round_{round_index}': row},
                     evaluation_key=key, minutes=round((time.monotonic() - started) / 60.0, 2))
        log['rounds'].append(entry)
        best = max(log['rounds'], key=lambda e: _score(e['closed_loop']))
        log['best_round'] = best['round']
        shutil.copyfile(best['checkpoint'], out_dir / 'best_closed_loop.pt')
        write_json(out_dir / 'dagger.json', log)
    return log


def evaluation_key(checkpoint: Path, plan: dict[str, Any], config: dict[str, Any]) -> str:
    """What a closed-loop evaluation depends on: the checkpoint's bytes and what an evaluate-policy report pairs on
    (worlds, routes, localisation, every episode setting), the planner's settings as resolved, so a changed default
    counts too."""
    from intentionnet_planner.search.config import PlannerConfig

    rules = config['evaluate']
    setup = {**evaluation_settings(plan['eval_worlds'], plan['eval_episodes'], rules['seed'], rules['localisation'],
                                   config),
             'planner': PlannerConfig.from_mapping(config['planner'], 'planner').to_dict(),
             'controller': controller_settings(config)}
    digest = hashlib.sha256(Path(checkpoint).read_bytes())
    digest.update(json.dumps(setup, sort_keys=True, default=str).encode())
    return digest.hexdigest()


def earlier_evaluation(checkpoint: Path, key: str) -> tuple[dict[str, Any], str] | None:
    """The closed-loop row the run that trained this checkpoint (RUN/round_K/train/last.pt) logged for it, and that
    run's log, if any."""
    parents = Path(checkpoint).resolve().parents
    log_path = parents[2] / 'dagger.json' if len(parents) > 2 else None
    if log_path is None or not log_path.is_file():
        return None
    rounds = json.loads(log_path.read_text()).get('rounds', [])
    row = next((next(iter(e['closed_loop'].values())) for e in rounds if e.get('evaluation_key') == key), None)
    return None if row is None else (row, str(log_path))


def _score(closed_loop: dict[str, Any]) -> tuple[float, float]:
    """Higher is better: success rate first, then fewer interventions per 100 m."""
    row = next(iter(closed_loop.values()))
    return row['success_rate'], -row['interventions_per_100m']


def collect(config: dict[str, Any], plan: dict[str, Any], checkpoint: Path, out_dir: Path, beta: float,
            round_index: int, progress: bool) -> dict[str, Any]:
    """Drive the DAgger worlds with the policy/expert mixture, recording the expert's labels."""
    from intentionnet_eval.imitation.generate_command import report_failures, summarise_run
    from intentionnet_eval.imitation.runner import Job, run_jobs

    sources = round_worlds(plan['worlds'], round_index) if plan['fresh_worlds'] else plan['worlds']
    jobs = [Job(index=i, source=sources[(round_index * plan['episodes'] + i) % len(sources)], route_kind='train',
                seed=plan['seed'] + 1000 * round_index, config=config, driver='mixture', dart_scale=0.0,
                expert_share=beta, localisation=plan['localisation'], out_dir=str(out_dir),
                policy_path=str(checkpoint))
            for i in range(plan['episodes'])]
    results = list(run_jobs(jobs, plan['workers'], f'dagger round {round_index}', progress, keep_going=True))
    summary, manifest = summarise_run(results)
    write_json(out_dir.parent / 'collected.json', {'summary': summary, **manifest})
    report_failures(f'dagger round {round_index}', summary, out_dir.parent / 'collected.json')
    if not manifest['episodes']:
        raise DaggerError(f'dagger round {round_index}: every episode failed; see {out_dir.parent / "collected.json"}')
    return summary


def round_worlds(sources: list[WorldSource], round_index: int) -> list[WorldSource]:
    """A round's own procedural worlds: the spec's seeds shifted by round x count (floor plans stay as given).

    Driving the same few layouts every round lets the policy learn them rather than the skill."""
    from intentionnet_eval.imitation.worlds import VALIDATION_SEED_BASE, WorldError

    shift = round_index * len(sources)
    shifted = [source if source.map_yaml is not None else replace(source, seed=source.seed + shift)
               for source in sources]
    if any(source.map_yaml is None and source.evaluation_only for source in shifted):
        raise WorldError(f'DAgger round {round_index}: fresh world seeds would reach the validation range '
                         f'({VALIDATION_SEED_BASE}); start the worlds spec at a lower seed or use fewer worlds')
    return shifted


def retrain(config: dict[str, Any], plan: dict[str, Any], bags: list[Path], folder: Path,
            previous: Path | None, progress: bool) -> tuple[Path, dict[str, Any]]:
    """Rebuild the aggregated dataset and train (continuing from the previous round's weights when given)."""
    from intentionnet_controller.dataset import build_dataset
    from intentionnet_controller.training import train

    controller = config['controller']
    dataset = folder / 'dataset'
    summary = build_dataset([str(b) for b in bags], dataset, controller, force=True, progress=progress)
    run_dir = folder / 'train'
    epochs = plan['epochs'] or controller.get('training', {}).get('epochs', 30)
    more = plan['epochs_per_round'] or max(1, epochs // 2)
    if previous is None:
        result = train(controller, dataset, run_dir, epochs=epochs, max_minutes=plan['max_minutes'],
                       progress=progress)
    elif (state := training_state(previous)) is None:   # a released checkpoint: a new run from its weights
        result = train(controller, dataset, run_dir, epochs=more, max_minutes=plan['max_minutes'],
                       init_from=previous, learning_rate=plan['learning_rate'], ema_decay=plan['ema_decay'],
                       progress=progress)
    else:
        last, done = state
        run_dir.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(last, run_dir / 'last.pt')
        result = train(None, dataset, run_dir, epochs=done + more, max_minutes=plan['max_minutes'], resume=True,
                       learning_rate=plan['learning_rate'], ema_decay=plan['ema_decay'], progress=progress)
    shutil.rmtree(dataset, ignore_errors=True)   # rebuilt from the bags next round; frees the disk
    training = {k: result[k] for k in ('epochs_done', 'seconds', 'frames_per_s', 'best_val_loss')}
    training.update(frames=summary['frames'], hours=summary['hours'], intentions=summary['intentions'])
    return run_dir / 'last.pt', training


def training_state(checkpoint: Path) -> tuple[Path, int] | None:
    """The run's last.pt (weights, optimiser, schedule) that a round trained from `checkpoint` resumes, and the
    epochs it has done; None for a released checkpoint, which holds weights only (models/decision_sim.pt)."""
    from intentionnet_controller.checkpoint import read_checkpoint, resumable

    last = checkpoint if checkpoint.name == 'last.pt' else checkpoint.parent / 'last.pt'
    payload = read_checkpoint(last) if last.is_file() else {}
    return (last, int(payload['epoch'])) if resumable(payload) else None


def describe(log: dict[str, Any]) -> str:
    """One line per round: data, closed-loop success and interventions."""
    from intentionnet_eval.imitation.evaluate_command import with_intervals

    lines = [f'{"round":<7}{"bags":>6}{"frames":>9}{"success":>16}{"interv/100m":>20}{"minutes":>9}  [95 % intervals]']
    for entry in log['rounds']:
        success, rate = with_intervals(next(iter(entry['closed_loop'].values())))
        frames = entry.get('training', {}).get('frames', 0)
        lines.append(f'{entry["round"]:<7}{entry["bags"]:>6}{frames:>9}{success:>16}{rate:>20}{entry["minutes"]:>9.1f}')
    lines.append(f'best round: {log["best_round"]} (copied to best_closed_loop.pt)')
    return '\n'.join(lines)
