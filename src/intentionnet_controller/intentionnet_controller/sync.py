"""Approximate time synchronisation of several streams (message_filters is not in the ROS wheels)."""

from __future__ import annotations

from collections import deque
from typing import Any


class ApproximateSync:
    """Pairs the newest message of the stream that just arrived with the nearest of every other stream."""

    def __init__(self, names: list[str], slop_s: float, queue: int = 10):
        self.names, self.slop = list(names), slop_s
        self.queues: dict[str, deque] = {name: deque(maxlen=queue) for name in names}
        self.last_stamp = -float('inf')

    def add(self, name: str, stamp: float, item: Any) -> tuple[float, dict[str, Any]] | None:
        """Queue a message; return (stamp of the set, {name: item}) when a new complete set exists."""
        self.queues[name].append((stamp, item))
        chosen = {name: (stamp, item)}
        for other in self.names:
            if other == name:
                continue
            if not self.queues[other]:
                return None
            chosen[other] = min(self.queues[other], key=lambda entry: abs(entry[0] - stamp))
        stamps = [s for s, _ in chosen.values()]
        if max(stamps) - min(stamps) > self.slop or min(stamps) <= self.last_stamp:
            return None
        self.last_stamp = max(stamps)
        for other, (used, _) in chosen.items():
            while self.queues[other] and self.queues[other][0][0] <= used:
                self.queues[other].popleft()
        return max(stamps), {n: item for n, (_, item) in chosen.items()}
