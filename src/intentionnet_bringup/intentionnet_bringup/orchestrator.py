"""Start a profile's nodes as processes, wait for their status, watch them, stop them in order."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from intentionnet_bringup.profile import NodeSpec, Profile


def restart_delay(restarts: int) -> float:
    """Exponential back-off between restarts of a crashing node: 1, 2, 4 ... 30 s."""
    return float(min(2 ** restarts, 30))


def node_command(spec: NodeSpec, params_file: Path) -> list[str]:
    """The command line of a node: its executable, then --ros-args with name, namespace, params, remaps."""
    if spec.command:
        base = list(spec.command)
    else:
        from ament_index_python.packages import get_package_prefix
        base = [str(Path(get_package_prefix(spec.package)) / 'lib' / spec.package / spec.executable)]
    args = ['--ros-args', '-r', f'__node:={spec.name}']
    if spec.namespace.strip('/'):
        args += ['-r', f'__ns:=/{spec.namespace.strip("/")}']
    for path in spec.params:
        args += ['--params-file', str(path)]
    args += ['--params-file', str(params_file)]
    for source, target in spec.remappings.items():
        args += ['-r', f'{source}:={target}']
    return base + args


@dataclass
class ManagedNode:
    """One node process and what the orchestrator knows of it."""

    spec: NodeSpec
    log_path: Path
    params_file: Path
    process: subprocess.Popen | None = None
    restarts: int = 0
    restart_at: float | None = None
    exit_codes: list[int] = field(default_factory=list)
    stopping: bool = False

    def start(self, env: dict[str, str]) -> None:
        """Spawn the process in its own session, so a terminal's Ctrl-C reaches only the orchestrator."""
        log = open(self.log_path, 'a')  # noqa: SIM115 - the child process keeps it
        log.write(f'\n--- start {time.strftime("%H:%M:%S")}: {" ".join(node_command(self.spec, self.params_file))}\n')
        log.flush()
        self.process = subprocess.Popen(
            node_command(self.spec, self.params_file), stdout=log, stderr=subprocess.STDOUT,
            env={**env, **self.spec.env}, start_new_session=True)
        log.close()
        self.restart_at = None

    def alive(self) -> bool:
        """Whether the process is running."""
        return self.process is not None and self.process.poll() is None

    def stop(self, timeout: float) -> int | None:
        """SIGINT, wait, SIGKILL the process group if it does not stop; the exit code."""
        self.stopping = True
        if self.process is None:
            return None
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        self.exit_codes.append(self.process.returncode)
        return self.process.returncode


class StackError(RuntimeError):
    """The stack could not be started or had to be stopped; the message says which node and why."""


class Orchestrator:
    """Runs a profile; the caller spins `ros_node` (statuses) and calls `poll()` regularly."""

    def __init__(self, profile: Profile, run_dir: Path, ros_node: Any,
                 overrides: dict[str, dict[str, Any]] | None = None):
        self.profile = profile
        self.run_dir = Path(run_dir)
        (self.run_dir / 'logs').mkdir(parents=True, exist_ok=True)
        (self.run_dir / 'params').mkdir(exist_ok=True)
        self.ros_node = ros_node
        self.last_status: dict[str, tuple[float, Any]] = {}
        self.nodes = [self._managed(spec, (overrides or {}).get(spec.name, {})) for spec in profile.nodes]
        self.events: list[str] = []
        self.failure: str | None = None

    def _managed(self, spec: NodeSpec, override: dict[str, Any]) -> ManagedNode:
        """Write the node's own parameter file (profile values, then the caller's overrides)."""
        params_file = self.run_dir / 'params' / f'{spec.name}.yaml'
        values = {**spec.parameters, **override}
        params_file.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
        from diagnostic_msgs.msg import DiagnosticArray
        self.ros_node.create_subscription(
            DiagnosticArray, spec.status_topic,
            lambda msg, name=spec.name: self.last_status.__setitem__(name, (time.monotonic(), msg)), 10)
        return ManagedNode(spec, self.run_dir / 'logs' / f'{spec.name}.log', params_file)

    def start(self, spin_once, should_abort=lambda: False) -> None:
        """Start nodes in order, each only after the previous one reported its status."""
        env = dict(os.environ)
        for managed in self.nodes:
            self._log(f'starting {managed.spec.name}')
            managed.start(env)
            timeout = managed.spec.startup_timeout_s or self.profile.startup_timeout_s
            deadline = time.monotonic() + timeout
            while managed.spec.name not in self.last_status:
                if should_abort():
                    raise StackError('interrupted while starting')
                if not managed.alive():
                    raise StackError(f'{managed.spec.name} exited with code {managed.process.returncode} while '
                                     f'starting; see {managed.log_path}')
                if time.monotonic() > deadline:
                    raise StackError(f'{managed.spec.name} published no status on {managed.spec.status_topic} '
                                     f'within {timeout:.0f} s; see {managed.log_path}')
                spin_once(0.05)
            self._log(f'{managed.spec.name} is up')

    def poll(self) -> bool:
        """Restart or give up on nodes that died; False once the stack must stop."""
        now = time.monotonic()
        for managed in self.nodes:
            if managed.alive() or managed.stopping:
                continue
            if managed.restart_at is None:
                code = managed.process.returncode
                managed.exit_codes.append(code)
                if managed.spec.on_exit != 'restart' or managed.restarts >= managed.spec.max_restarts:
                    self.failure = f'{managed.spec.name} exited with code {code}; see {managed.log_path}'
                    self._log(self.failure)
                    return False
                managed.restart_at = now + restart_delay(managed.restarts)
                self._log(f'{managed.spec.name} exited with code {code}; restarting in '
                          f'{managed.restart_at - now:.0f} s')
            elif now >= managed.restart_at:
                managed.restarts += 1
                self.last_status.pop(managed.spec.name, None)
                managed.start(dict(os.environ))
                self._log(f'{managed.spec.name} restarted ({managed.restarts}/{managed.spec.max_restarts})')
        return True

    def stop(self) -> bool:
        """Stop in reverse start order (the controller first, the bridge last); True if all exited cleanly."""
        clean = True
        for managed in reversed(self.nodes):
            code = managed.stop(self.profile.stop_timeout_s)
            self._log(f'stopped {managed.spec.name} (exit code {code})')
            clean &= code in (0, None)
        return clean and self.failure is None

    def _log(self, text: str) -> None:
        """Keep an event list for the run folder."""
        line = f'{time.strftime("%H:%M:%S")} {text}'
        self.events.append(line)
        with open(self.run_dir / 'orchestrator.log', 'a') as log:
            log.write(line + '\n')
