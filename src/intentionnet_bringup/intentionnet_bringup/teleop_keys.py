"""Keyboard bindings of `intentionnet teleop`: intention buttons and a velocity override."""

from __future__ import annotations

from dataclasses import dataclass

INTENTION_KEYS = {'a': 'left', 'w': 'forward', 'd': 'right', 's': 'stop'}
# Velocity override, teleop_twist_keyboard layout: (linear sign, angular sign).
MOTION_KEYS = {'i': (1, 0), 'u': (1, 1), 'o': (1, -1), 'j': (0, 1), 'l': (0, -1),
               ',': (-1, 0), 'k': (0, 0)}
HELP = """\
intention buttons (sent continuously, like the paper's operator):  a left   w forward   d right   s stop
velocity override (held = sent, released = back to the controller):
      u  i  o        i/, forward/back   j/l turn on the spot   u/o arc   k zero
      j  k  l        +/- change speed (x1.1)
         ,           q quit"""


@dataclass
class TeleopState:
    """What the operator currently asks for."""

    intention: str = 'forward'
    linear_speed: float = 0.5
    angular_speed: float = 0.6
    override: tuple[float, float] | None = None
    quit: bool = False

    def press(self, key: str) -> None:
        """Apply one key press."""
        if key in INTENTION_KEYS:
            self.intention = INTENTION_KEYS[key]
        elif key in MOTION_KEYS:
            linear, angular = MOTION_KEYS[key]
            self.override = (linear * self.linear_speed, angular * self.angular_speed)
        elif key in '+-':
            factor = 1.1 if key == '+' else 1 / 1.1
            self.linear_speed *= factor
            self.angular_speed *= factor
        elif key in ('q', '\x03'):
            self.quit = True
