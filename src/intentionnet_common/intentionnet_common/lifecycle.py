"""Run a node until SIGINT/SIGTERM and shut down cleanly, exit code 0."""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


def run_node(make_node: Callable[[], object], args: list[str] | None = None) -> int:
    """Spin the node made by make_node; on SIGINT/SIGTERM call its `on_shutdown` (if any) and exit 0.

    The signal handlers only set a flag: raising from a handler could land inside rclpy's C calls and
    surface as an unrelated RuntimeError, and rclpy's own handlers would invalidate the context before
    on_shutdown can send a last message.
    """
    rclpy.init(args=args if args is not None else sys.argv, signal_handler_options=rclpy.SignalHandlerOptions.NO)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    node = None
    try:
        try:
            node = make_node()
        except (ValueError, OSError, RuntimeError) as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 1
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
    except ExternalShutdownException:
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
