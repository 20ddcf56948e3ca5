"""`intentionnet play BAG`: republish a recording on its topics in real time through rclpy (raw CDR)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from intentionnet_common.messages import message_class


def parse_remaps(items: list[str]) -> dict[str, str]:
    """['a:=b', ...] -> {'/a': 'b'}; names are compared with a leading slash."""
    remaps = {}
    for item in items:
        if ':=' not in item:
            raise ValueError(f'--remap {item!r}: expected FROM:=TO')
        source, target = item.split(':=', 1)
        remaps['/' + source.lstrip('/')] = target
    return remaps


def output_topic(topic: str, remaps: dict[str, str]) -> str:
    """The name to publish on: remapped, else the bag's name made relative (so a namespace applies)."""
    return remaps.get(topic, topic.lstrip('/'))


def register(subparsers) -> None:
    """`intentionnet play`."""
    parser = subparsers.add_parser(
        'play', help='republish a bag on its topics in real time',
        description='Reads a rosbag2 folder (MCAP or sqlite3) with rosbags and publishes every message as raw '
                    'CDR through rclpy, paced by the recorded receive times. Topics are published with relative '
                    'names (set ROS_NAMESPACE-style namespaces with --ros-args after --).')
    parser.add_argument('bag', metavar='BAG', help='rosbag2 folder')
    parser.add_argument('--rate', type=float, default=1.0, help='speed factor (2: twice real time)')
    parser.add_argument('--loop', action='store_true', help='start again at the end')
    parser.add_argument('--remap', action='append', default=[], metavar='A:=B', help='publish topic A as B')
    parser.add_argument('--topics', nargs='+', metavar='T', help='only these bag topics')
    parser.add_argument('--delay', type=float, default=1.0,
                        help='at most this many seconds to wait, before playing, for every topic to have a '
                             'subscriber (playing starts as soon as all have one)')
    parser.add_argument('--ack-timeout', type=float, default=5.0,
                        help='at most this many seconds to wait at the end for subscribers to acknowledge the '
                             'last messages (reliable QoS) before exiting')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Publish until the bag ends (or forever with --loop, until Ctrl-C / SIGTERM)."""
    import rclpy
    from rclpy.qos import QoSProfile

    from .bags import BagError, open_reader

    if args.rate <= 0:
        print('error: --rate must be positive', file=sys.stderr)
        return 1
    try:
        remaps = parse_remaps(args.remap)
    except ValueError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 1
    rclpy.init(args=[])
    node = rclpy.create_node('bag_player')
    published = 0
    try:
        with open_reader(Path(args.bag)) as reader:
            wanted = {'/' + t.lstrip('/') for t in args.topics} if args.topics else None
            publishers = {}
            for conn in reader.connections:
                if wanted is not None and conn.topic not in wanted:
                    continue
                cls = message_class(conn.msgtype)
                if cls is None:
                    print(f'warning: {conn.topic}: type {conn.msgtype} is not installed, skipped', file=sys.stderr)
                    continue
                publishers[conn.id] = node.create_publisher(cls, output_topic(conn.topic, remaps),
                                                            QoSProfile(depth=100))
            _wait_for_subscribers(publishers.values(), args.delay)
            while True:
                published += _play_once(reader, publishers, args.rate)
                if not args.loop:
                    break
            _wait_for_acks(publishers.values(), args.ack_timeout)
    except BagError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    print(f'published {published} messages')
    return 0


def _wait_for_subscribers(publishers, timeout_s: float) -> None:
    """Messages published before a subscriber has matched are lost: give discovery its time, but no more."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not all(p.get_subscription_count() > 0 for p in publishers):
        time.sleep(0.05)


def _wait_for_acks(publishers, timeout_s: float) -> None:
    """Destroying a publisher drops what reliable subscribers have not taken yet."""
    from rclpy.duration import Duration

    deadline = time.monotonic() + timeout_s
    for publisher in publishers:
        publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))


def _play_once(reader, publishers: dict, rate: float) -> int:
    """One pass over the bag, paced against the wall clock."""
    first, started, count = None, time.monotonic(), 0
    for conn, stamp, raw in reader.messages(connections=[c for c in reader.connections if c.id in publishers]):
        first = stamp if first is None else first
        wait = started + (stamp - first) / 1e9 / rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        publishers[conn.id].publish(bytes(raw))
        count += 1
    return count
