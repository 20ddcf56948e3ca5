"""Pairing with an earlier report: which settings differences refuse it, and which new keys do not."""

import copy

import pytest

from intentionnet_common.config import ConfigError
from intentionnet_eval.imitation.config import DEFAULTS
from intentionnet_eval.imitation.report_settings import (
    check_same_settings,
    controller_settings,
    evaluation_settings,
    settings_digest,
)
from intentionnet_eval.imitation.worlds import parse_world_spec


@pytest.fixture
def settings():
    return evaluation_settings(parse_world_spec('corridors:2@11'), 3, (7, 8), 'odometry', copy.deepcopy(DEFAULTS))


def report_of(settings, with_settings=True):
    """The head of an --out report driven under SETTINGS."""
    return {'settings_sha256': settings_digest(settings), **({'settings': settings} if with_settings else {})}


def test_settings_are_stored_as_json_reads_them_back(settings):
    assert settings['seed'] == [7, 8] and settings['worlds'] == ['corridors-11', 'corridors-12']
    assert isinstance(settings['episode']['lpe_size_px'], int)


def test_a_report_from_before_a_new_key_pairs_when_the_key_is_at_its_default(settings):
    earlier = copy.deepcopy(settings)
    del earlier['episode']['expert_follows']
    del earlier['scan_matching']
    added = check_same_settings('old.json', report_of(earlier), settings)
    assert added[0] == 'episode.expert_follows = "truth"' and added[1].startswith('scan_matching = {')


def test_a_new_key_away_from_its_default_is_refused_by_name(settings):
    earlier = copy.deepcopy(settings)
    del earlier['episode']['expert_follows']
    settings['episode']['expert_follows'] = 'estimate'
    with pytest.raises(ConfigError, match=r'old.json: .*episode.expert_follows \(new since the earlier report'):
        check_same_settings('old.json', report_of(earlier), settings)


def test_a_changed_setting_is_refused_naming_both_values(settings):
    earlier = copy.deepcopy(settings)
    earlier['routes']['eval']['min_turns'] = 2
    earlier['localisation'] = 'truth'
    with pytest.raises(ConfigError, match=r'localisation: "truth" there, "odometry" here; '
                                          r'routes.eval.min_turns: 2 there, 3 here; drive both here'):
        check_same_settings('old.json', report_of(earlier), settings)


def test_a_removed_key_is_a_difference(settings):
    earlier = copy.deepcopy(settings)
    earlier['episode']['retired_knob'] = 1.0
    with pytest.raises(ConfigError, match=r'episode.retired_knob \(only in the earlier report\)'):
        check_same_settings('old.json', report_of(earlier), settings)


def test_a_report_that_stored_only_its_digest_must_match_it(settings):
    check_same_settings('same.json', report_of(settings, with_settings=False), settings)
    earlier = copy.deepcopy(settings)
    del earlier['episode']['expert_follows']
    with pytest.raises(ConfigError, match=r'settings_sha256 [0-9a-f]{64} against [0-9a-f]{64}\); drive both here'):
        check_same_settings('old.json', report_of(earlier, with_settings=False), settings)


def test_how_a_policy_is_run_is_the_controllers_not_the_routes(settings):
    # mirror averaging is recorded with the controller's row: a plain report pairs with a mirror-averaged run
    mirrored = copy.deepcopy(DEFAULTS)
    mirrored['episode']['mirror_average'] = True
    now = evaluation_settings(parse_world_spec('corridors:2@11'), 3, (7, 8), 'odometry', mirrored)
    assert 'mirror_average' not in now['episode'] and now == settings
    assert check_same_settings('plain.json', report_of(settings), now) == []
    assert controller_settings(mirrored) == {'mirror_average': True}
