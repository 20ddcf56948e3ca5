"""`intentionnet eval SUITE`: the paper's experiments (Tables 1-3, the long-range runs) from one command."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

SUITE_HELP = {
    'controllers': 'Table 1: DLM, LPE, PID and DWA on five hand-sketched task maps (interventions, time, jerk)',
    'scenarios': 'Table 2: an adversarial pedestrian in a 2.5 m corridor and five low bins (success, interventions)',
    'robustness': 'Table 3: DECISION vs DWA with wrong maps (no obstacles, scaled, hand-drawn) of an office',
    'long-range': 'Section 7: routes of hundreds of metres across buildings and outdoors on odometry alone',
}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `eval` with one sub-command per suite."""
    parser = subparsers.add_parser('eval', help="run the paper's experiments (tables 1-3, long-range)",
                                   description="Closed-loop evaluation in the MuJoCo simulator, without ROS. Each "
                                   'suite writes table.md (the paper\'s layout, our numbers beside the paper\'s), '
                                   'results.json (every trial, the exact configuration, the checkpoint hashes) and '
                                   'PNG plots under --out/SUITE.')
    suites = parser.add_subparsers(dest='suite', metavar='SUITE', required=True)
    for name, text in SUITE_HELP.items():
        sub = suites.add_parser(name, help=text, description=text)
        sub.add_argument('--trials', type=int, metavar='N', help='trials per setting (default: from the config)')
        sub.add_argument('--seed', type=int, default=0, help='seed of worlds, noise and start jitter (default 0)')
        sub.add_argument('--quick', action='store_true', help='a small subset that runs in CI in under a minute')
        sub.add_argument('--json', action='store_true', help='print the result rows as JSON instead of the table')
        sub.add_argument('--config', type=Path, help='evaluation YAML (default: config/eval.yaml)')
        sub.add_argument('--out', type=Path, default=Path('runs/eval'), help='results folder (default: %(default)s)')
        sub.add_argument('--no-progress', action='store_true', help='no progress bars')
        sub.set_defaults(func=run)


def repository_root() -> Path:
    """Where config/ and models/ are: the launcher's root, else the current directory."""
    return Path(os.environ.get('INTENTIONNET_ROOT', os.getcwd())).resolve()


def run(args: argparse.Namespace) -> int:
    """Run one suite; exit 2 on a bad configuration."""
    os.environ.setdefault('MUJOCO_GL', 'egl')
    from intentionnet_common.config import ConfigError
    from intentionnet_eval.suites import SUITE_RUNNERS
    from intentionnet_eval.suites.common import make_context
    from intentionnet_eval.suites.config import load_eval_config

    if args.trials is not None and args.trials < 1:
        print('error: --trials must be at least 1', file=sys.stderr)
        return 2
    root = repository_root()
    try:
        config = load_eval_config(args.config, root)
    except ConfigError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    try:
        import torch

        torch.set_num_threads(max(1, (os.cpu_count() or 2) // 2))
    except ImportError:
        pass
    out = args.out if args.out.is_absolute() else Path.cwd() / args.out
    ctx = make_context(args.suite, config, root, args.seed, args.quick, args.trials, out / args.suite,
                       progress=not args.no_progress and not args.json)
    try:
        result = SUITE_RUNNERS[args.suite](ctx)
    except (ConfigError, ValueError, RuntimeError) as exc:
        print(f'error: {args.suite}: {exc}', file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps({'suite': args.suite, 'out_dir': result['out_dir'], 'rows': result['rows']}, indent=1,
                         default=str))
    else:
        print(result['markdown'])
        print(f'results: {result["out_dir"]}')
    return 0
