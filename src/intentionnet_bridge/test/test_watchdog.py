"""The watchdog stops a robot whose commands stop."""

from intentionnet_bridge.watchdog import CommandWatchdog


def test_stale_commands_become_stop():
    watchdog = CommandWatchdog(0.25)
    assert watchdog.current(0.0) == (0.0, 0.0, 0.0)
    watchdog.command(1.0, 0.0, 0.5, now=1.0)
    assert watchdog.current(1.2) == (1.0, 0.0, 0.5) and watchdog.active(1.2)
    assert watchdog.current(1.3) == (0.0, 0.0, 0.0) and not watchdog.active(1.3)
    assert watchdog.timeouts == 1
    watchdog.command(0.3, 0.1, 0.0, now=2.0)
    assert watchdog.current(2.1) == (0.3, 0.1, 0.0)
