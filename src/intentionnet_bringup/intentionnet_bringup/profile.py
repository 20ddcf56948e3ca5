"""Stack profiles: which nodes to start, with which parameters, and what to do when one dies."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from intentionnet_common.config import ConfigError, load_yaml

NODE_KEYS = {'name', 'package', 'executable', 'command', 'params', 'parameters', 'remappings',
             'namespace', 'env', 'on_exit', 'max_restarts', 'startup_timeout_s'}
PROFILE_KEYS = {'name', 'description', 'namespace', 'nodes', 'record', 'startup_timeout_s', 'stop_timeout_s'}
ON_EXIT = ('restart', 'stop')


@dataclass
class NodeSpec:
    """One node process of a profile."""

    name: str
    package: str | None = None
    executable: str | None = None
    command: list[str] | None = None
    params: list[Path] = field(default_factory=list)
    parameters: dict[str, Any] = field(default_factory=dict)
    remappings: dict[str, str] = field(default_factory=dict)
    namespace: str = ''
    env: dict[str, str] = field(default_factory=dict)
    on_exit: str = 'stop'
    max_restarts: int = 3
    startup_timeout_s: float | None = None

    @property
    def fully_qualified_name(self) -> str:
        """`/ns/name`, as ROS resolves it."""
        return f'{"/" + self.namespace.strip("/") if self.namespace.strip("/") else ""}/{self.name}'

    @property
    def status_topic(self) -> str:
        """Every node of the stack reports on `~/status`."""
        return f'{self.fully_qualified_name}/status'


@dataclass
class Profile:
    """A whole stack: nodes in start order (stopped in reverse) and what to record."""

    name: str
    nodes: list[NodeSpec]
    record_topics: list[str] = field(default_factory=list)
    startup_timeout_s: float = 60.0
    stop_timeout_s: float = 10.0
    description: str = ''

    def node(self, name: str) -> NodeSpec:
        """The node called name, or a clear error."""
        for spec in self.nodes:
            if spec.name == name:
                return spec
        raise ConfigError(f'profile {self.name}: no node "{name}" (nodes: {", ".join(n.name for n in self.nodes)})')


def load_profile(path: str | Path, root: Path) -> Profile:
    """Read and validate a profile; every problem is listed at once."""
    path = Path(path)
    data = load_yaml(path)
    problems = [f'{path}: unknown key "{k}" (known: {", ".join(sorted(PROFILE_KEYS))})'
                for k in data if k not in PROFILE_KEYS]
    raw_nodes = data.get('nodes')
    if not isinstance(raw_nodes, list) or not raw_nodes:
        problems.append(f'{path}: "nodes" must be a non-empty list')
        raw_nodes = []
    namespace = str(data.get('namespace', ''))
    nodes = [spec for index, raw in enumerate(raw_nodes)
             if (spec := _node_spec(raw, index, path, root, namespace, problems)) is not None]
    names = [n.name for n in nodes]
    problems += [f'{path}: node name "{n}" is used twice' for n in sorted({n for n in names if names.count(n) > 1})]
    record = data.get('record', {}) or {}
    if problems:
        raise ConfigError('\n'.join(problems))
    return Profile(name=str(data.get('name', path.stem)), nodes=nodes,
                   record_topics=list(record.get('topics', [])),
                   startup_timeout_s=float(data.get('startup_timeout_s', 60.0)),
                   stop_timeout_s=float(data.get('stop_timeout_s', 10.0)),
                   description=str(data.get('description', '')))


def _node_spec(raw: Any, index: int, path: Path, root: Path, namespace: str,
               problems: list[str]) -> NodeSpec | None:
    """One validated node entry, or None with its problems appended."""
    where = f'{path}: nodes[{index}]'
    if not isinstance(raw, dict) or 'name' not in raw:
        problems.append(f'{where}: expected a mapping with at least "name"')
        return None
    where = f'{path}: node "{raw["name"]}"'
    before = len(problems)
    problems += [f'{where}: unknown key "{k}"' for k in raw if k not in NODE_KEYS]
    if not raw.get('command') and not (raw.get('package') and raw.get('executable')):
        problems.append(f'{where}: needs "package" and "executable", or "command"')
    if raw.get('on_exit', 'stop') not in ON_EXIT:
        problems.append(f'{where}: on_exit must be one of {", ".join(ON_EXIT)}, got {raw["on_exit"]!r}')
    params = [root / p for p in raw.get('params', [])]
    problems += [f'{where}: parameter file {p} does not exist' for p in params if not p.is_file()]
    if len(problems) > before:
        return None
    return NodeSpec(
        name=str(raw['name']), package=raw.get('package'), executable=raw.get('executable'),
        command=[str(c) for c in raw['command']] if raw.get('command') else None, params=params,
        parameters=dict(raw.get('parameters', {})), remappings=dict(raw.get('remappings', {})),
        namespace=str(raw.get('namespace', namespace)), env={k: str(v) for k, v in raw.get('env', {}).items()},
        on_exit=raw.get('on_exit', 'stop'), max_restarts=int(raw.get('max_restarts', 3)),
        startup_timeout_s=raw.get('startup_timeout_s'))
