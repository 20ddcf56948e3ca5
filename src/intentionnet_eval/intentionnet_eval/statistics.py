"""95 % confidence intervals for closed-loop results: a dozen routes moves success by 8 points a route, so every
figure carries its interval, and two controllers on the same routes are compared route by route."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
RESAMPLES = 2000
SEED = 0            # the intervals of a report are reproducible


def success_interval(successes: int, routes: int) -> tuple[float, float]:
    """Wilson score interval of a success rate (sensible at 0 or all successes, unlike the normal one)."""
    if routes == 0:
        return 0.0, 1.0
    interval = stats.binomtest(successes, routes).proportion_ci(CONFIDENCE, method='wilson')
    return float(interval.low), float(interval.high)


def rate_interval(counts, lengths_m) -> tuple[float, float]:
    """Percentile bootstrap over routes of events per 100 m of route (the ratio of sums, routes resampled whole);
    `counts` and `lengths_m` are sequences, one entry per route."""
    return _bootstrap((np.asarray(counts, float), np.asarray(lengths_m, float)), _per_100m)


def paired_difference(first: list[dict[str, Any]], second: list[dict[str, Any]]) -> dict[str, Any]:
    """second - first on the same routes (matched by index): success points and interventions per 100 m, with
    bootstrap intervals that resample routes whole, so a hard route counts against both alike."""
    by_index = {episode['index']: episode for episode in first}
    pairs = [(by_index[e['index']], e) for e in second if e['index'] in by_index]
    if not pairs:
        raise ValueError('no route in common: the two controllers were not driven on the same routes')
    if any(a['route_length_m'] != b['route_length_m'] for a, b in pairs):
        raise ValueError('episodes with the same index have different routes: not one evaluation')
    success = np.array([[a['success'], b['success']] for a, b in pairs], float)
    counts = np.array([[a['interventions'], b['interventions']] for a, b in pairs], float)
    lengths = np.array([a['route_length_m'] for a, _ in pairs], float)
    success_change = success[:, 1] - success[:, 0]
    count_change = counts[:, 1] - counts[:, 0]
    return {'routes': len(pairs),
            'success_points': round(100.0 * float(success_change.mean()), 1),
            'success_points_ci95': _rounded(_bootstrap((100.0 * success_change,), _mean), 1),
            'interventions_per_100m': round(float(_per_100m(count_change, lengths)), 3),
            'interventions_per_100m_ci95': _rounded(_bootstrap((count_change, lengths), _per_100m), 3)}


def _per_100m(counts: np.ndarray, lengths: np.ndarray, axis: int = -1) -> np.ndarray:
    """Events per 100 m of the routes taken together."""
    return 100.0 * counts.sum(axis) / np.maximum(lengths.sum(axis), 1e-9)


def _mean(values: np.ndarray, axis: int = -1) -> np.ndarray:
    """The mean, in the vectorised form scipy's bootstrap calls."""
    return values.mean(axis)


def _bootstrap(samples: tuple[np.ndarray, ...], statistic) -> tuple[float, float]:
    """A percentile interval (BCa fails on the all-zero columns a perfect controller gives), degenerate if constant."""
    if len(samples[0]) < 2 or all(np.ptp(s) == 0 for s in samples) or not np.any(samples[0]):
        value = float(statistic(*samples))
        return value, value
    result = stats.bootstrap(samples, statistic, paired=True, vectorized=True, confidence_level=CONFIDENCE,
                             n_resamples=RESAMPLES, method='percentile', rng=np.random.default_rng(SEED))
    return float(result.confidence_interval.low), float(result.confidence_interval.high)


def _rounded(interval: tuple[float, float], digits: int) -> list[float]:
    """[low, high] for JSON."""
    return [round(interval[0], digits), round(interval[1], digits)]
