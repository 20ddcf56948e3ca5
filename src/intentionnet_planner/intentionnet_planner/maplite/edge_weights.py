"""Online intra-map edge weights: running means of odometry distances walked between Exits, kept beside the bundle."""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import yaml

HEADER = ('# Intra-map edge weights learned online: running mean of the odometry distance walked between\n'
          '# two Exits of one floor plan. Written by intentionnet; replaces the A* estimate on the next load.\n')


class EdgeWeightsError(ValueError):
    """edge_weights.yaml is malformed; the message names the file and the entry."""


class EdgeWeights:
    """Running means per unordered Exit pair, persisted as edge_weights.yaml."""

    def __init__(self, path: Path, entries: dict[tuple[str, str], tuple[float, int]] | None = None) -> None:
        self.path = path
        self._entries = dict(entries or {})

    @staticmethod
    def _key(a: str, b: str) -> tuple[str, str]:
        return (a, b) if a <= b else (b, a)

    @classmethod
    def load(cls, path: Path) -> EdgeWeights:
        """Read the file if present (a missing file is an empty table)."""
        if not path.is_file():
            return cls(path)
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise EdgeWeightsError(f'{path}: cannot read learned edge weights ({exc})') from exc
        entries: dict[tuple[str, str], tuple[float, int]] = {}
        for index, entry in enumerate(data.get('edges', []) if isinstance(data, dict) else [None]):
            try:
                a, b = entry['exits']
                mean, walks = float(entry['mean_m']), int(entry['walks'])
            except (TypeError, KeyError, ValueError) as exc:
                raise EdgeWeightsError(f'{path}: edges[{index}]: expected {{exits: [a, b], mean_m, walks}}') from exc
            if not (mean > 0 and math.isfinite(mean) and walks > 0):
                raise EdgeWeightsError(f'{path}: edges[{index}]: mean_m and walks must be positive')
            entries[cls._key(str(a), str(b))] = (mean, walks)
        return cls(path, entries)

    def items(self):
        """((a, b), (mean_m, walks)) pairs."""
        return self._entries.items()

    def walks(self, a: str, b: str) -> int:
        """How many walks the mean is over."""
        return self._entries.get(self._key(a, b), (0.0, 0))[1]

    def record(self, a: str, b: str, distance_m: float) -> float:
        """Fold one walked distance into the running mean; return the new mean."""
        if not (isinstance(distance_m, int | float) and math.isfinite(distance_m) and distance_m > 0):
            raise ValueError(f'walked distance must be a positive number of metres, got {distance_m!r}')
        mean, walks = self._entries.get(self._key(a, b), (0.0, 0))
        walks += 1
        mean += (float(distance_m) - mean) / walks
        self._entries[self._key(a, b)] = (mean, walks)
        return mean

    def save(self) -> None:
        """Write the table atomically."""
        edges = [{'exits': [a, b], 'mean_m': round(mean, 3), 'walks': walks}
                 for (a, b), (mean, walks) in sorted(self._entries.items())]
        text = HEADER + yaml.safe_dump({'edges': edges}, sort_keys=False)
        with tempfile.NamedTemporaryFile('w', dir=self.path.parent, prefix='.edge_weights-', delete=False) as handle:
            handle.write(text)
        os.replace(handle.name, self.path)
