"""Confidence intervals of closed-loop results and the route-by-route comparison of two controllers."""

from __future__ import annotations

import pytest

from intentionnet_eval.imitation.evaluate_command import aggregate, compare_checkpoints, table
from intentionnet_eval.statistics import paired_difference, rate_interval, success_interval


def episodes(interventions: list[int], lengths: list[float] | None = None) -> list[dict]:
    """Episode summaries as evaluate-policy writes them (success: no intervention)."""
    lengths = lengths or [100.0 + 10 * i for i in range(len(interventions))]
    return [{'index': i, 'world': f'w{i}', 'route_length_m': length, 'success': count == 0, 'reached_goal': True,
             'interventions': count, 'collisions': count, 'mean_jerk': 0.5, 'driven_m': length,
             'sim_time_s': length / 0.6, 'final_drift_m': 0.3, 'interventions_log': []}
            for i, (count, length) in enumerate(zip(interventions, lengths, strict=True))]


def test_the_success_interval_is_wilsons():
    assert success_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    low, high = success_interval(4, 12)
    assert low == pytest.approx(0.138, abs=1e-3) and high == pytest.approx(0.609, abs=1e-3)
    assert success_interval(10, 10)[1] == pytest.approx(1.0)


def test_the_rate_interval_holds_the_estimate_narrows_with_routes_and_repeats():
    counts, lengths = [0, 3, 3, 2, 0, 5, 0, 0, 1, 0, 3, 1], [120.0] * 12
    low, high = rate_interval(counts, lengths)
    assert low < 100 * sum(counts) / sum(lengths) < high
    assert (low, high) == rate_interval(counts, lengths)   # a report's intervals are reproducible
    wide = rate_interval(counts[:4], lengths[:4])
    assert wide[1] - wide[0] > high - low
    assert rate_interval([0, 0, 0], [100.0, 150.0, 90.0]) == (0.0, 0.0)   # a clean controller: no spread to show


def test_a_paired_difference_is_zero_for_the_same_driving_and_sure_of_a_route_by_route_gain():
    base = episodes([2, 1, 3, 2, 1, 2, 4, 1, 2, 3])
    same = paired_difference(base, base)
    assert same['interventions_per_100m'] == 0 and same['interventions_per_100m_ci95'] == [0.0, 0.0]
    better = paired_difference(base, episodes([1, 0, 2, 1, 0, 1, 3, 0, 1, 2]))
    assert better['routes'] == 10 and better['success_points'] == 30.0
    assert better['interventions_per_100m_ci95'][1] < 0   # one fewer on every route: surely better
    low, high = better['success_points_ci95']
    assert 0 <= low < 30 < high   # three routes of ten: could be none
    with pytest.raises(ValueError, match='different routes'):
        paired_difference(base, episodes([1] * 10, [50.0] * 10))


def test_the_table_shows_intervals_and_compares_checkpoints_against_the_first():
    report = {'worlds': ['w'] * 10, 'episodes_per_world': 1, 'localisation': 'odometry',
              'episodes': {'old': episodes([2] * 10), 'new': episodes([1] * 10)}}
    report['controllers'] = {name: aggregate(results) for name, results in report['episodes'].items()}
    report['comparisons'] = compare_checkpoints(report, ['old', 'new'])
    text = table(report)
    assert '0% [0%-28%]' in text
    assert 'new - old on the same 10 routes: success +0 points [+0, +0], interventions per 100 m -0.69' in text


def test_the_dagger_log_shows_intervals_and_reads_rows_evaluated_before_there_were():
    from intentionnet_eval.imitation.dagger_command import describe

    new_row = aggregate(episodes([0, 1, 0, 2]))
    old_row = {'success_rate': 0.5, 'interventions_per_100m': 1.2}   # a reused evaluation from an older dagger.json
    log = {'best_round': 1, 'rounds': [
        {'round': 0, 'bags': 4, 'minutes': 1.0, 'closed_loop': {'round_0': old_row}},
        {'round': 1, 'bags': 5, 'minutes': 2.0, 'training': {'frames': 900}, 'closed_loop': {'round_1': new_row}}]}
    text = describe(log)
    low, high = new_row['success_rate_ci95']
    assert f'50% [{low:.0%}-{high:.0%}]' in text.splitlines()[2]
    assert '50%' in text.splitlines()[1] and '1.20' in text.splitlines()[1]
