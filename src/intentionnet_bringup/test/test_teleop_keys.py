import pytest

from intentionnet_bringup.teleop_keys import TeleopState


def test_intention_buttons_and_override():
    state = TeleopState()
    for key, word in [('a', 'left'), ('d', 'right'), ('s', 'stop'), ('w', 'forward')]:
        state.press(key)
        assert state.intention == word
    assert state.override is None
    state.press('u')
    assert state.override == pytest.approx((0.5, 0.6))
    state.press('+')
    state.press('l')
    assert state.override == pytest.approx((0.0, -0.66))
    state.press('q')
    assert state.quit
