"""`intentionnet bench`: run the speed benchmarks in benchmarks/ (each prints figures and ratios)."""

from __future__ import annotations

import argparse
import subprocess
import sys

from intentionnet_bringup.test_command import workspace_root


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `bench` subcommand."""
    parser = subparsers.add_parser(
        'bench', help='run the speed benchmarks (benchmarks/bench_*.py)',
        description='Runs benchmark scripts one after the other. Each measures its baseline in the same run and '
                    'prints figures and ratios; nothing is asserted. Extra arguments after -- go to every script.')
    parser.add_argument('names', nargs='*', metavar='NAME',
                        help='benchmarks to run, e.g. planner sim (default: all; --list shows them)')
    parser.add_argument('--list', action='store_true', help='list the benchmarks and exit')
    parser.add_argument('extra', nargs=argparse.REMAINDER, help=argparse.SUPPRESS)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the chosen scripts; the exit code is the first failure's."""
    scripts = {p.stem.removeprefix('bench_'): p for p in sorted((workspace_root() / 'benchmarks').glob('bench_*.py'))}
    if args.list:
        print('\n'.join(scripts))
        return 0
    unknown = [n for n in args.names if n not in scripts]
    if unknown:
        print(f'unknown benchmark(s): {", ".join(unknown)} (known: {", ".join(scripts)})', file=sys.stderr)
        return 2
    extra = [a for a in args.extra if a != '--']
    failures = 0
    for name in args.names or scripts:
        print(f'\n==> {name}: {scripts[name].name}', flush=True)
        failures += subprocess.run([sys.executable, str(scripts[name]), *extra]).returncode != 0
    return 1 if failures else 0
