"""A run of the whole stack from the command line: run folder, orchestrator, signals, clean stop."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path
from typing import Any

from intentionnet_bringup.orchestrator import Orchestrator, StackError
from intentionnet_bringup.profile import Profile


def new_run_dir(root: Path, label: str) -> Path:
    """<runs>/<date>-<time>-<label>, unique; <runs> is runs/ of the workspace, or $INTENTIONNET_RUNS/runs."""
    runs = Path(os.environ.get('INTENTIONNET_RUNS', root)) / 'runs'
    stamp = time.strftime('%Y%m%d-%H%M%S')
    path = runs / f'{stamp}-{label}'
    suffix = 1
    while path.exists():
        suffix += 1
        path = runs / f'{stamp}-{label}-{suffix}'
    path.mkdir(parents=True)
    return path


class StackSession:
    """Context manager: starts the profile on enter, stops it in order on exit, whatever happened."""

    def __init__(self, profile: Profile, run_dir: Path, overrides: dict[str, dict[str, Any]],
                 node_name: str = 'intentionnet_cli'):
        self.profile = profile
        self.run_dir = run_dir
        self.overrides = overrides
        self.node_name = node_name
        self.interrupted = False
        self.clean = False

    def __enter__(self) -> StackSession:
        import rclpy
        rclpy.init(signal_handler_options=rclpy.SignalHandlerOptions.NO)
        self.node = rclpy.create_node(self.node_name)
        self._previous = {sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
        self.orchestrator = Orchestrator(self.profile, self.run_dir, self.node, self.overrides)
        try:
            self.orchestrator.start(self.spin_once, should_abort=lambda: self.interrupted)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def _on_signal(self, signum, _frame) -> None:
        """Ask the loop to end; the stack is stopped in order by __exit__."""
        self.interrupted = True

    def spin_once(self, timeout: float = 0.05) -> None:
        """Process callbacks of the CLI's own node."""
        import rclpy
        rclpy.spin_once(self.node, timeout_sec=timeout)

    def healthy(self) -> bool:
        """False once a node died for good or the user interrupted."""
        return not self.interrupted and self.orchestrator.poll()

    def __exit__(self, exc_type, exc, tb) -> None:
        import rclpy
        self.clean = self.orchestrator.stop()
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self.node.destroy_node()
        rclpy.shutdown()


__all__ = ['StackError', 'StackSession', 'new_run_dir']
