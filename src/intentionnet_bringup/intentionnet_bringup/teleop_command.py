"""`intentionnet teleop`: shared autonomy from the keyboard, DLM intentions and a velocity override."""

from __future__ import annotations

import argparse
import select
import sys
import termios
import time
import tty

from intentionnet_bringup.teleop_keys import HELP, MOTION_KEYS, TeleopState


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the `teleop` subcommand."""
    parser = subparsers.add_parser(
        'teleop', help='send DLM intentions and a velocity override from the keyboard',
        description='Replaces the planner as the source of intention/dlm (and latches an operator\'s empty '
                    'intention/rule, {}, which every checkpoint drives under), and overrides the controller through '
                    'cmd_vel/teleop (the cmd_vel_mux gives it priority while keys are held). ' + HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--rate', type=float, default=10.0, help='publishing rate in Hz (default 10)')
    parser.add_argument('--hold', type=float, default=0.3,
                        help='seconds a velocity key counts as held after its last repeat (default 0.3)')
    parser.add_argument('--namespace', default='', help='robot namespace')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Read keys in cbreak mode and publish until q or Ctrl-C."""
    if not sys.stdin.isatty():
        print('intentionnet teleop needs a terminal (stdin is not a TTY)', file=sys.stderr)
        return 2
    import rclpy
    from geometry_msgs.msg import Twist
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from std_msgs.msg import String

    from intentionnet_common.intention_rule import OPERATOR_RULE, encode_rule
    rclpy.init()
    node = rclpy.create_node('teleop', namespace=args.namespace or None)
    intention_pub = node.create_publisher(String, 'intention/dlm', 10)
    # a person's words follow no planner rule: latch the empty one so the controller drives them
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    rule_pub = node.create_publisher(String, 'intention/rule', latched)
    rule_pub.publish(String(data=encode_rule(OPERATOR_RULE)))
    twist_pub = node.create_publisher(Twist, 'cmd_vel/teleop', 10)
    state, last_motion = TeleopState(), 0.0
    print(HELP)
    saved = termios.tcgetattr(sys.stdin)
    try:
        tty.setcbreak(sys.stdin.fileno())
        while not state.quit:
            if select.select([sys.stdin], [], [], 1.0 / args.rate)[0]:
                key = sys.stdin.read(1)
                state.press(key)
                if key in MOTION_KEYS:
                    last_motion = time.monotonic()
            intention_pub.publish(String(data=state.intention))
            if state.override is not None and time.monotonic() - last_motion < args.hold:
                msg = Twist()
                msg.linear.x, msg.angular.z = state.override
                twist_pub.publish(msg)
            print(f'\rintention: {state.intention:8s} speed {state.linear_speed:.2f} m/s', end='', flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        termios.tcsetattr(sys.stdin, termios.TCSADRAIN, saved)
        intention_pub.publish(String(data='stop'))
        node.destroy_node()
        rclpy.shutdown()
        print()
    return 0
