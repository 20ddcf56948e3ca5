"""Turn a training checkpoint into a shippable one: weights and config only, no optimiser state (a third the size).

Usage: python -m intentionnet_eval.imitation.release RUN/last.pt models/decision_sim.pt
"""

from __future__ import annotations

import sys
from pathlib import Path


def release_checkpoint(source: Path, target: Path) -> str:
    """Write target without the training-only state; returns its SHA-256. The result still loads with load_policy."""
    from intentionnet_common.files import file_sha256
    from intentionnet_controller import load_policy
    from intentionnet_controller.checkpoint import TRAINING_ONLY_KEYS, read_checkpoint, save_checkpoint

    payload = read_checkpoint(source)
    save_checkpoint(target, {k: v for k, v in payload.items() if k not in TRAINING_ONLY_KEYS})
    load_policy(target)   # fails loudly (CheckpointError naming the file) if anything needed was dropped
    return file_sha256(target)


def main(argv: list[str] | None = None) -> int:
    """Command-line entry: SOURCE TARGET."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    digest = release_checkpoint(Path(args[0]), Path(args[1]))
    print(f'{args[1]}: {Path(args[1]).stat().st_size / 2**20:.1f} MiB, sha256 {digest}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
