import pytest

from intentionnet_common.intention_rule import OPERATOR_RULE, decode_rule, encode_rule, rule_differences


def test_a_rule_goes_through_its_message_unchanged():
    rule = {'turn_threshold_deg': 30.0, 'max_influence_radius_m': 5.0, 'min_influence_radius_m': 0}
    assert decode_rule(encode_rule(rule)) == rule


@pytest.mark.parametrize('text, says', [('{"a": 1', 'not JSON'), ('[1, 2]', 'JSON object'),
                                        ('{"a": "5"}', '"a" must be a finite number'),
                                        ('{"a": true}', '"a" must be a finite number'),
                                        ('{"a": NaN}', '"a" must be a finite number')])
def test_a_malformed_rule_message_says_what_is_wrong(text, says):
    with pytest.raises(ValueError, match=says):
        decode_rule(text)


def test_differences_name_each_setting_trained_then_current():
    trained = {'turn_threshold_deg': 30.0, 'max_influence_radius_m': 5.0}
    assert rule_differences(trained, {'turn_threshold_deg': 30.0, 'max_influence_radius_m': 17.0}) == [
        'max_influence_radius_m: 5.0 -> 17.0']
    assert rule_differences(trained, {'turn_merge_m': 2.0}) == ['turn_merge_m: None -> 2.0']
    assert rule_differences(trained, dict(trained)) == []


def test_an_operators_empty_rule_differs_from_no_trained_rule():
    trained = {'turn_threshold_deg': 30.0}
    assert decode_rule(encode_rule(OPERATOR_RULE)) == OPERATOR_RULE
    assert rule_differences(trained, OPERATOR_RULE) == []
