"""Declare node parameters with descriptors from one table, so defaults live in one place."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


@dataclass(frozen=True)
class Param:
    """One parameter: default, meaning and, for numbers, an allowed range."""

    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    read_only: bool = False


def declare(node, table: dict[str, Param]) -> dict[str, Any]:
    """Declare every parameter of the table and return their values (from YAML or defaults)."""
    values = {}
    for name, spec in table.items():
        descriptor = ParameterDescriptor(description=spec.description, read_only=spec.read_only)
        if spec.low is not None and isinstance(spec.default, float):
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
        elif spec.low is not None and isinstance(spec.default, int) and not isinstance(spec.default, bool):
            descriptor.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
        values[name] = node.declare_parameter(name, spec.default, descriptor).value
    return values


def values_from_file(table: dict[str, Param], path) -> dict[str, Any]:
    """The values a node declaring `table` would get from parameter file `path`, without ROS, so an evaluation
    runs a component as its node would: the file's value or the default, checked for type and range as ROS
    checks them: statically typed, so 1 is no float (ConfigError naming the file and the key)."""
    from intentionnet_common.config import ConfigError, load_ros_parameters

    given = load_ros_parameters(path)
    values = {}
    for name, spec in table.items():
        value = given.get(name, spec.default)
        if type(value) is not type(spec.default):
            raise ConfigError(f'{path}: "{name}" must be {type(spec.default).__name__}, got {value!r}')
        if spec.low is not None and not isinstance(value, (bool, str)) and not spec.low <= value <= spec.high:
            raise ConfigError(f'{path}: "{name}" must be in [{spec.low}, {spec.high}], got {value!r}')
        values[name] = value
    return values
