"""YAML configuration with defaults in one file and clear errors on bad keys."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A configuration file or key is wrong; the message names the file and the key."""


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping, naming the file in any error."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError as exc:
        raise ConfigError(f'{path}: file not found') from exc
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML: {exc}') from exc
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f'{path}: expected a mapping at the top level, got {type(data).__name__}')
    return data


def load_ros_parameters(path: str | Path) -> dict[str, Any]:
    """The `ros__parameters` of a ROS parameter file's one node entry (`/**:` or a node name)."""
    data = load_yaml(path)
    try:
        values = next(iter(data.values()))['ros__parameters']
    except (StopIteration, KeyError, TypeError):
        raise ConfigError(f'{path}: expected "/**: ros__parameters: {{...}}"') from None
    if not isinstance(values, dict):
        raise ConfigError(f'{path}: "ros__parameters" must be a mapping')
    return dict(values)


def merge_config(defaults: dict[str, Any], overrides: dict[str, Any], source: str = '<config>',
                 prefix: str = '') -> dict[str, Any]:
    """Overlay overrides on defaults; an unknown key or a wrong type is an error, not a silent default."""
    merged = copy.deepcopy(defaults)
    for key, value in overrides.items():
        where = f'{prefix}{key}'
        if key not in defaults:
            known = ', '.join(sorted(defaults))
            raise ConfigError(f'{source}: unknown key "{where}" (known: {known})')
        default = defaults[key]
        if isinstance(default, dict):
            if not isinstance(value, dict):
                raise ConfigError(f'{source}: "{where}" must be a mapping')
            merged[key] = merge_config(default, value, source, where + '.')
        else:
            merged[key] = _checked_value(default, value, source, where)
    return merged


def _checked_value(default: Any, value: Any, source: str, where: str) -> Any:
    """Accept ints for floats, reject other type changes."""
    if default is None or value is None:
        return value
    if isinstance(default, bool) != isinstance(value, bool):
        raise ConfigError(f'{source}: "{where}" must be a boolean, got {value!r}')
    if isinstance(default, float) and isinstance(value, int):
        return float(value)
    if not isinstance(value, type(default)):
        raise ConfigError(
            f'{source}: "{where}" must be {type(default).__name__}, got {type(value).__name__} {value!r}')
    return value
