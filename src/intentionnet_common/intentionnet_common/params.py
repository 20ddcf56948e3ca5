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
