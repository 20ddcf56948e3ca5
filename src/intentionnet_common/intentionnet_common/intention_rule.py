"""The DLM intention rule (the planner settings that decide when a word is issued) as data and as a message.

A controller was trained on words issued under one rule; the planner publishes the rule it issues them under
(`intention/rule`, latched), so a controller trained under another one can refuse to drive. A person pressing the
words (`intentionnet teleop`) follows no rule and latches the empty one, `{}`, which differs from none."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any


def rule_differences(trained: Mapping[str, Any], current: Mapping[str, Any]) -> list[str]:
    """'key: trained -> current' for each setting of the current rule that the trained one sets otherwise."""
    return [f'{key}: {trained.get(key)!r} -> {value!r}' for key, value in current.items() if trained.get(key) != value]


OPERATOR_RULE: dict[str, float] = {}   # words a person issues: no setting to differ from a checkpoint's


def encode_rule(rule: Mapping[str, Any]) -> str:
    """The rule as the JSON text of an `intention/rule` message."""
    return json.dumps(dict(rule), sort_keys=True)


def decode_rule(text: str) -> dict[str, float]:
    """An `intention/rule` message's rule ({}: an operator's words); ValueError saying what is wrong when it is not a
    JSON object of numbers."""
    try:
        rule = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f'intention/rule is not JSON ({exc})') from exc
    if not isinstance(rule, dict):
        raise ValueError(f'intention/rule must be a JSON object of settings, got {text[:80]!r}')
    for key, value in rule.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f'intention/rule: "{key}" must be a finite number, got {value!r}')
    return rule
