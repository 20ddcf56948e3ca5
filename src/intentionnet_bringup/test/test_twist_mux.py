import pytest

from intentionnet_bringup.twist_mux import MuxInput, TwistMux


def make_mux():
    return TwistMux([MuxInput('controller', 10, 0.5), MuxInput('teleop', 100, 0.5)])


def test_fresh_teleop_overrides_the_controller_then_deadman_hands_back():
    mux = make_mux()
    mux.offer('controller', 0.0, 0.8, 0.1)
    assert mux.select(0.1) == ('controller', (0.8, 0.1))
    mux.offer('teleop', 0.2, 0.0, 0.5)
    mux.offer('controller', 0.3, 0.8, 0.1)
    assert mux.select(0.4) == ('teleop', (0.0, 0.5))
    mux.offer('controller', 0.9, 0.7, 0.0)
    assert mux.select(1.0) == ('controller', (0.7, 0.0))


def test_everything_stale_means_stop():
    mux = make_mux()
    mux.offer('controller', 0.0, 1.0, 0.0)
    assert mux.select(2.0) == (None, (0.0, 0.0))
    assert make_mux().select(0.0) == (None, (0.0, 0.0))


def test_duplicate_names_are_rejected():
    with pytest.raises(ValueError, match='unique'):
        TwistMux([MuxInput('a', 1, 1.0), MuxInput('a', 2, 1.0)])
