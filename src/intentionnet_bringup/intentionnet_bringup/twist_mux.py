"""Velocity arbitration for shared autonomy: the highest-priority fresh source wins (like twist_mux)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MuxInput:
    """One velocity source: higher priority wins while its last command is younger than timeout_s."""

    name: str
    priority: int
    timeout_s: float


class TwistMux:
    """Keeps the last command of each source and picks the one to forward."""

    def __init__(self, inputs: list[MuxInput]):
        if len({i.name for i in inputs}) != len(inputs):
            raise ValueError('twist mux: input names must be unique')
        self.inputs = sorted(inputs, key=lambda i: -i.priority)
        self._last: dict[str, tuple[float, tuple[float, float]]] = {}

    def offer(self, name: str, time_s: float, linear: float, angular: float) -> None:
        """Record a command from a source."""
        self._last[name] = (time_s, (linear, angular))

    def select(self, time_s: float) -> tuple[str | None, tuple[float, float]]:
        """The winning source and its command; (None, zero) when every source is stale: the robot stops."""
        for source in self.inputs:
            last = self._last.get(source.name)
            if last is not None and time_s - last[0] <= source.timeout_s:
                return source.name, last[1]
        return None, (0.0, 0.0)
