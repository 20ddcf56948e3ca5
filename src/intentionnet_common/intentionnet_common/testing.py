"""Test isolation for ROS: a private ROS_DOMAIN_ID per test process, node processes that always stop."""

from __future__ import annotations

import atexit
import fcntl
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

# Domain IDs whose DDS ports fit below the Linux ephemeral range (REP-independent Fast DDS rule).
_DOMAIN_IDS = range(1, 101)
_held_locks: list = []


def claim_ros_domain() -> int:
    """Lock a domain ID no other test process on this machine holds, set it in the environment."""
    lock_dir = Path(tempfile.gettempdir()) / 'intentionnet-ros-domains'
    lock_dir.mkdir(exist_ok=True)
    for domain in _DOMAIN_IDS:
        handle = open(lock_dir / f'{domain}.lock', 'w')  # noqa: SIM115 - held for the process lifetime
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            continue
        if not _held_locks:
            atexit.register(_release_domains)
        _held_locks.append(handle)
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        return domain
    raise RuntimeError('no free ROS_DOMAIN_ID between 1 and 100: too many test processes at once')


def _release_domains() -> None:
    """Close the lock files at exit (the locks go with them), rather than leave it to the interpreter."""
    while _held_locks:
        _held_locks.pop().close()


def wait_for(condition: Callable[[], bool], timeout: float, what: str, poll: Callable[[], None] | None = None) -> None:
    """Poll until condition holds, spinning `poll` between checks; fail naming what was awaited."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(f'timed out after {timeout:.1f} s waiting for {what}')
        if poll is not None:
            poll()
        else:
            time.sleep(0.02)


class RecorderCounts:
    """The messages a recorder node reports written per topic (its DiagnosticArray status): a bag holds only what
    the recorder took, so a test waits on these before it stops the recorder."""

    def __init__(self, node, status_topic: str = 'recorder/status'):
        from diagnostic_msgs.msg import DiagnosticArray

        from intentionnet_common.status import status_values

        self._values: dict[str, str] = {}
        node.create_subscription(DiagnosticArray, status_topic, lambda msg: self._values.update(status_values(msg)),
                                 10)

    def written(self, topic: str) -> int:
        """Messages of a topic (absolute name, as the recorder reports it) written so far."""
        return int(self._values.get(f'count {topic}', 0))


class NodeProcess:
    """A node started as its own process, stopped with SIGINT, killed if it will not stop."""

    def __init__(self, command: list[str], env: dict[str, str] | None = None):
        self.command = command
        handle, name = tempfile.mkstemp(prefix='node-', suffix='.log')
        self.log_path = Path(name)
        self._log_handle = os.fdopen(handle, 'w')   # closed in stop(); the test shows it when it fails
        self.process = subprocess.Popen(
            command, env={**os.environ, **(env or {})}, stdout=self._log_handle,
            stderr=subprocess.STDOUT, start_new_session=True)

    def stop(self, sig: int = signal.SIGINT, timeout: float = 10.0) -> int:
        """Send sig, wait, escalate to SIGKILL; return the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        self._log_handle.close()
        return self.process.returncode

    def output_tail(self, lines: int = 40) -> str:
        """The last lines the node printed (its log and any traceback)."""
        return '\n'.join(self.log_path.read_text(errors='replace').splitlines()[-lines:])


@contextmanager
def node_processes(*commands: list[str], env: dict[str, str] | None = None) -> Iterator[list[NodeProcess]]:
    """Start several node processes and always stop them, even when the test fails (then print what each said)."""
    started: list[NodeProcess] = []
    failed = False
    try:
        for command in commands:
            started.append(NodeProcess(command, env))
        yield started
    except BaseException:
        failed = True
        raise
    finally:
        for process in reversed(started):
            process.stop()
        for process in started:
            if failed:
                print(f'--- {" ".join(process.command)}: last lines ---\n{process.output_tail()}', file=sys.stderr)
            process.log_path.unlink(missing_ok=True)
