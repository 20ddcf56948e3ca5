"""The `intentionnet` command: one front door whose subcommands are registered by the packages that own them."""

from __future__ import annotations

import argparse
import sys
from importlib import metadata

ENTRY_POINT_GROUP = 'intentionnet.commands'


def build_parser() -> argparse.ArgumentParser:
    """Collect every package's subcommands from the `intentionnet.commands` entry points."""
    parser = argparse.ArgumentParser(
        prog='intentionnet',
        description='Kilo-IntentionNet: map-lite planning steering a learned visual controller (DECISION).',
    )
    parser.add_argument('--version', action='version',
                        version=f'intentionnet {metadata.version("intentionnet_bringup")}')
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    for entry_point in sorted(metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        entry_point.load()(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Dispatch to the chosen subcommand; each returns its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, 'func', None):
        parser.print_help()
        return 2
    return int(args.func(args) or 0)


if __name__ == '__main__':
    sys.exit(main())
