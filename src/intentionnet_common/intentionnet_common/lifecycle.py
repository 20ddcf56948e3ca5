"""Run a node until SIGINT/SIGTERM and shut down cleanly, exit code 0."""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


def run_node(make_node: Callable[[], object], args: list[str] | None = None) -> int:
    """Spin the node made by make_node; on a signal call its `on_shutdown` (if any) and exit 0."""
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    try:
        try:
            node = make_node()
        except (ValueError, OSError, RuntimeError) as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 1
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        signal.signal(signal.SIGTERM, lambda *_: _raise_interrupt())
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            on_shutdown = getattr(node, 'on_shutdown', None)
            if on_shutdown is not None:
                on_shutdown()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


def _raise_interrupt() -> None:
    """Turn SIGTERM into the same path as Ctrl-C."""
    raise KeyboardInterrupt
