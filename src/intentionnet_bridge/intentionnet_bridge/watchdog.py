"""Velocity command watchdog: a robot whose commands stop must stop, whichever backend drives it."""

from __future__ import annotations

from dataclasses import dataclass

STOP = (0.0, 0.0, 0.0)


@dataclass
class CommandWatchdog:
    """Holds the latest (forward, lateral, angular) command; after `timeout_s` without one it says stop."""

    timeout_s: float = 0.25

    def __post_init__(self) -> None:
        self._command = STOP
        self._stamp: float | None = None
        self.last_command_at: float | None = None  # never cleared: when the newest command came
        self.timeouts = 0

    def command(self, forward: float, lateral: float, angular: float, now: float) -> None:
        """A new command arrived at time `now` (seconds, any monotonic clock)."""
        self._command = (float(forward), float(lateral), float(angular))
        self._stamp = self.last_command_at = now

    def current(self, now: float) -> tuple[float, float, float]:
        """The command to execute now: the latest one, or stop once it is older than the timeout."""
        if self._stamp is None:
            return STOP
        if now - self._stamp > self.timeout_s:
            self._stamp = None
            self._command = STOP
            self.timeouts += 1
            return STOP
        return self._command

    def active(self, now: float) -> bool:
        """Whether a fresh command is being executed."""
        return self._stamp is not None and now - self._stamp <= self.timeout_s
