"""diagnostic_msgs status helpers: every node reports on `<node>/status` the same way."""

from __future__ import annotations

from collections.abc import Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

# As ints: the message class exposes its level constants as one-byte `bytes`.
OK, WARN, ERROR, STALE = 0, 1, 2, 3


def make_status(node, level: int | bytes, message: str, values: Mapping[str, object]) -> DiagnosticArray:
    """One DiagnosticArray with a single status named after the node."""
    status = DiagnosticStatus()
    status.level = bytes([level if isinstance(level, int) else level[0]])
    status.name = node.get_fully_qualified_name()
    status.message = message
    status.hardware_id = node.get_name()
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    array = DiagnosticArray()
    array.header.stamp = node.get_clock().now().to_msg()
    array.status = [status]
    return array


def status_values(array: DiagnosticArray) -> dict[str, str]:
    """The key/values of the first status, for readers of the topic."""
    return {kv.key: kv.value for kv in array.status[0].values} if array.status else {}


def status_level(array: DiagnosticArray) -> int:
    """The level of the first status as an int (the message stores it as a byte)."""
    if not array.status:
        return STALE
    level = array.status[0].level
    return level[0] if isinstance(level, (bytes, bytearray)) else int(level)
