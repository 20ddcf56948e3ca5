"""The paper's experiments as suites: Table 1 (controllers), Table 2 (scenarios), Table 3 (robustness), long range."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def _controllers(ctx) -> dict[str, Any]:
    from intentionnet_eval.suites.controllers import run

    return run(ctx)


def _scenarios(ctx) -> dict[str, Any]:
    from intentionnet_eval.suites.scenarios import run

    return run(ctx)


def _robustness(ctx) -> dict[str, Any]:
    from intentionnet_eval.suites.robustness import run

    return run(ctx)


def _long_range(ctx) -> dict[str, Any]:
    from intentionnet_eval.suites.long_range import run

    return run(ctx)


SUITE_RUNNERS: dict[str, Callable[[Any], dict[str, Any]]] = {
    'controllers': _controllers, 'scenarios': _scenarios, 'robustness': _robustness, 'long-range': _long_range}
