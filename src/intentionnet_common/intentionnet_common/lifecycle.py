"""Run a node until SIGINT/SIGTERM and shut down cleanly, exit code 0."""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


def run_node(make_node: Callable[[], object], args: list[str] | None = None) -> int:
    """Spin the node made by make_node; on a signal call its `on_shutdown` (if any) and exit 0."""
    # Our own handlers: rclpy's would invalidate the context before on_shutdown can send a last message.
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=rclpy.SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: _raise_interrupt())
    signal.signal(signal.SIGTERM, lambda *_: _raise_interrupt())
    node = None
    try:
        try:
            node = make_node()
        except (ValueError, OSError, RuntimeError) as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 1
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if node is not None:
            on_shutdown = getattr(node, 'on_shutdown', None)
            if on_shutdown is not None:
                on_shutdown()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


def _raise_interrupt() -> None:
    """Turn SIGINT and SIGTERM into one path: leave spin, then on_shutdown with a valid context."""
    raise KeyboardInterrupt
