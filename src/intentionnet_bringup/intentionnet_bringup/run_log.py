"""What a run of the stack records for its report: trajectories per layer, commands, intentions, events."""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from intentionnet_eval.metrics import RunMetrics, summarise_run


@dataclass
class RunLog:
    """Samples in arrival order; positions are (layer, x, y) in that layer's frame."""

    truth: list[tuple[float, str, float, float]] = field(default_factory=list)
    estimate: list[tuple[float, str, float, float]] = field(default_factory=list)
    commands: list[tuple[float, float, float]] = field(default_factory=list)
    intention_changes: list[tuple[float, str, float, float, str]] = field(default_factory=list)
    collisions: list[tuple[float, str, float, float]] = field(default_factory=list)
    interventions: list[tuple[float, str, float, float]] = field(default_factory=list)
    planned: dict[str, list[np.ndarray]] = field(default_factory=lambda: defaultdict(list))

    def add_truth(self, t: float, layer: str, x: float, y: float) -> None:
        """A ground-truth pose."""
        self.truth.append((t, layer, x, y))

    def add_intention(self, t: float, word: str) -> None:
        """Record the intention only where it changes, at the true position."""
        if self.intention_changes and self.intention_changes[-1][4] == word:
            return
        _, layer, x, y = self.truth[-1] if self.truth else (t, '', np.nan, np.nan)
        self.intention_changes.append((t, layer, x, y, word))

    def layers(self) -> list[str]:
        """Layers in the order the robot visited them, then planned-only ones."""
        seen: list[str] = []
        for _, layer, _, _ in self.truth:
            if layer not in seen:
                seen.append(layer)
        return seen + [layer for layer in self.planned if layer not in seen]

    def metrics(self, success: bool) -> RunMetrics:
        """The paper's metrics of this run; drift compares the last estimate and truth in one layer."""
        times = np.array([s[0] for s in self.truth]) if self.truth else np.zeros(1)
        xy = _continuous_track(self.truth)
        commands = np.array(self.commands) if self.commands else np.zeros((1, 3))
        return summarise_run(success, len(self.interventions), times, xy, commands[:, 1], commands[:, 2],
                             final_drift_m=self.final_drift(), command_times=commands[:, 0])

    def final_drift(self) -> float | None:
        """Distance between the last estimate and the last truth, when both are in the same layer."""
        if not (self.estimate and self.truth) or self.estimate[-1][1] != self.truth[-1][1]:
            return None
        return float(np.hypot(self.estimate[-1][2] - self.truth[-1][2], self.estimate[-1][3] - self.truth[-1][3]))

    def save(self, path: Path) -> None:
        """All samples as JSON, so a report can be redrawn without rerunning."""
        data = {k: getattr(self, k) for k in ('truth', 'estimate', 'commands', 'intention_changes',
                                               'collisions', 'interventions')}
        data['planned'] = {layer: [p.tolist() for p in polylines] for layer, polylines in self.planned.items()}
        Path(path).write_text(json.dumps(data))


def _continuous_track(truth: list[tuple[float, str, float, float]]) -> np.ndarray:
    """Positions with layer changes removed as jumps: each layer's piece is shifted to continue the last."""
    if not truth:
        return np.zeros((1, 2))
    pieces, offset, previous_layer, last = [], np.zeros(2), truth[0][1], None
    for _, layer, x, y in truth:
        point = np.array([x, y])
        if layer != previous_layer and last is not None:
            offset = last - point
            previous_layer = layer
        last = point + offset
        pieces.append(last)
    return np.array(pieces)
