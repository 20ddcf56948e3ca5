"""`planner_node`: goals and localised poses in; DLM and LPE intentions, the plan and Exit crossings out."""

from __future__ import annotations

import json
import sys
from dataclasses import fields

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import Path
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import Image, NavSatFix
from std_msgs.msg import Bool, String
from visualization_msgs.msg import Marker, MarkerArray

from intentionnet_common import status
from intentionnet_common.geometry import quaternion_from_yaw
from intentionnet_common.intention_rule import encode_rule
from intentionnet_common.lifecycle import run_node
from intentionnet_common.messages import pose2d_from_msg
from intentionnet_common.params import Param, declare
from intentionnet_planner.intentions.session import PlannerSession
from intentionnet_planner.maplite import Place, load_site, parse_place
from intentionnet_planner.search.config import FIELD_HELP, NODE_PARAMETERS, PlannerConfig

_RANGES = {'turn_threshold_deg': (1.0, 179.0), 'off_route_updates': (1, 1000), 'turn_round_deg': (1.0, 180.0),
           'turn_round_done_deg': (1.0, 180.0)}
PARAMS = {name: Param(default, description, low, high)
          for name, (default, description, low, high) in NODE_PARAMETERS.items()}
PARAMS.update({item.name: Param(item.default, FIELD_HELP[item.name], *_RANGES.get(item.name, (0.0, 1e4)))
               for item in fields(PlannerConfig)})
WORD_RGBA = {'left': (1.0, 0.6, 0.0, 1.0), 'right': (0.6, 0.2, 0.8, 1.0), 'stop': (0.9, 0.1, 0.1, 1.0)}


class PlannerNode(Node):
    """Subscribes `localisation/pose`, `goal`, `goal/fix`; publishes intentions, `plan/*` and `~/status`."""

    def __init__(self) -> None:
        super().__init__('planner')
        self.params = declare(self, PARAMS)
        if not self.params['site']:
            raise ValueError('parameter "site" is empty: give the path to a site bundle (folder or site.yaml)')
        config = PlannerConfig.from_mapping({f.name: self.params[f.name] for f in fields(PlannerConfig)},
                                            'planner parameters')
        site = load_site(self.params['site'], robot_radius=self.params['robot_radius_m'])
        self.session = PlannerSession(site, config, self.params['past_path_length_m'],
                                      self.params['learn_edge_weights'])
        if self.params['start']:
            self.session.start = parse_place(site, self.params['start'])
        self.error = ''
        self.last_replan = -1e9
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.dlm_pub = self.create_publisher(String, 'intention/dlm', 10)
        self.turn_round_pub = self.create_publisher(Bool, 'intention/turn_round', 10)
        self.lpe_pub = self.create_publisher(Image, 'intention/lpe', qos_profile_sensor_data)
        self.path_pub = self.create_publisher(Path, 'plan/path', latched)
        self.markers_pub = self.create_publisher(MarkerArray, 'plan/markers', latched)
        self.exit_pub = self.create_publisher(String, 'plan/exit_crossed', 10)
        self.rule_pub = self.create_publisher(String, 'intention/rule', latched)
        self.rule_pub.publish(String(data=encode_rule(config.intention_rule())))   # for the controller's check
        self.status_pub = self.create_publisher(DiagnosticArray, '~/status', 10)
        self.create_subscription(PoseStamped, 'localisation/pose', self.on_pose, 10)
        self.create_subscription(PoseStamped, 'goal', self.on_goal, 10)
        self.create_subscription(NavSatFix, 'goal/fix', self.on_goal_fix, 10)
        self.create_timer(1.0 / self.params['intention_rate_hz'], self.publish_intentions)
        self.create_timer(1.0 / self.params['status_rate_hz'], self.report)
        self.get_logger().info(f'site "{site.name}": {len(site.local_maps)} floor plans, {len(site.exits)} Exits, '
                               f'GPS layer {"yes" if site.gps_layer else "no"}')

    def now(self) -> float:
        """Seconds on the node clock."""
        return self.get_clock().now().nanoseconds * 1e-9

    def on_goal(self, msg: PoseStamped) -> None:
        """A goal on a layer (frame_id: a local map id or `utm`)."""
        self.set_goal(Place(msg.header.frame_id, msg.pose.position.x, msg.pose.position.y))

    def on_goal_fix(self, msg: NavSatFix) -> None:
        """A GPS goal, converted to UTM on the site's zone."""
        projection = self.session.site.projection
        if projection is None:
            self.fail(f'goal/fix ignored: site "{self.session.site.name}" has no GPS layer')
            return
        self.set_goal(Place('utm', *projection.to_utm(msg.latitude, msg.longitude)))

    def set_goal(self, goal) -> None:
        """Plan to a new goal now, or when the first pose arrives."""
        try:
            route = self.session.set_goal(goal)
        except ValueError as exc:  # PlanningError and bad places
            self.fail(f'goal {goal.layer}:{goal.x:.2f},{goal.y:.2f} rejected: {exc}')
            return
        self.error = ''
        if route is None:
            self.get_logger().info('goal set; planning when the first localisation pose arrives')
        else:
            self.announce_route('new goal')

    def on_pose(self, msg: PoseStamped) -> None:
        """Track the pose; announce Exit crossings; replan when off route."""
        pose = pose2d_from_msg(msg.pose)
        had_route = self.session.route is not None
        try:
            update = self.session.update_pose(msg.header.frame_id, pose)
        except ValueError as exc:
            self.fail(f'planning from the first pose failed: {exc}')
            return
        if not had_route and self.session.route is not None:
            self.announce_route('first pose')
        if update.crossing is not None:
            self.exit_pub.publish(String(data=json.dumps(update.crossing)))
            self.get_logger().info(f'exit crossed: {update.crossing}')
        if update.off_route and self.now() - self.last_replan >= self.params['replan_min_interval_s']:
            self.last_replan = self.now()
            try:
                self.session.replan()
            except ValueError as exc:
                self.fail(f'replan after leaving the route failed: {exc}')
                return
            self.announce_route('off route')

    def announce_route(self, why: str) -> None:
        """Log the route and publish plan/path and plan/markers."""
        route = self.session.route
        self.error = ''
        self.get_logger().info(f'route ({why}): {route.length_m:.1f} m through {" > ".join(route.layers)}, '
                               f'{len(route.intentions)} intentions')
        self.path_pub.publish(self.path_message(route))
        self.markers_pub.publish(self.markers_message(route))

    def path_message(self, route) -> Path:
        """The whole route; each pose carries its own layer as frame_id (the header has the first)."""
        msg = Path()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = route.legs[0].layer
        for leg in route.legs:
            for (x, y), yaw in zip(leg.path, _headings(leg.path), strict=True):
                pose = PoseStamped()
                pose.header.stamp, pose.header.frame_id = msg.header.stamp, leg.layer
                pose.pose.position.x, pose.pose.position.y = float(x), float(y)
                o = pose.pose.orientation
                o.x, o.y, o.z, o.w = quaternion_from_yaw(yaw)
                msg.poses.append(pose)
        return msg

    def markers_message(self, route) -> MarkerArray:
        """A line strip per leg and a labelled sphere per intention, each in its layer's frame."""
        stamp = self.get_clock().now().to_msg()
        markers = [Marker(action=Marker.DELETEALL)]
        for index, leg in enumerate(route.legs):
            line = Marker(ns='route', id=index, type=Marker.LINE_STRIP, action=Marker.ADD)
            line.header.frame_id, line.header.stamp = leg.layer, stamp
            line.scale.x = 0.2
            line.color.b, line.color.a = 1.0, 1.0
            line.pose.orientation.w = 1.0
            line.points = [_point(x, y) for x, y in leg.control]
            markers.append(line)
        for index, intention in enumerate(route.intentions):
            r, g, b, a = WORD_RGBA.get(intention.word, (1.0, 1.0, 1.0, 1.0))
            for kind, ns, size in ((Marker.SPHERE, 'intentions', 0.6), (Marker.TEXT_VIEW_FACING, 'words', 1.0)):
                marker = Marker(ns=ns, id=index, type=kind, action=Marker.ADD, text=intention.word)
                marker.header.frame_id, marker.header.stamp = intention.layer, stamp
                marker.pose.position = _point(*intention.position)
                marker.pose.position.z = 0.0 if kind == Marker.SPHERE else 1.0
                marker.pose.orientation.w = 1.0
                marker.scale.x = marker.scale.y = marker.scale.z = size
                marker.color.r, marker.color.g, marker.color.b, marker.color.a = r, g, b, a
                markers.append(marker)
        return MarkerArray(markers=markers)

    def publish_intentions(self) -> None:
        """The DLM word at a fixed rate (after whether its left / right is a turn round), and the LPE image once a
        pose is known."""
        self.turn_round_pub.publish(Bool(data=self.session.turning_round))
        self.dlm_pub.publish(String(data=self.session.word))
        image = self.session.lpe(self.params['lpe_size_px'], self.params['lpe_width_m'])
        if image is None:
            return
        msg = Image(height=image.shape[0], width=image.shape[1], encoding='rgb8', is_bigendian=0,
                    step=image.shape[1] * 3, data=image.tobytes())
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = 'base_link'
        self.lpe_pub.publish(msg)

    def fail(self, message: str) -> None:
        """Log and keep the error for the status until the next good plan."""
        self.error = message
        self.get_logger().error(message)

    def report(self) -> None:
        """~/status: layer, distance left, intention, off-route count, last Exit crossed."""
        values = self.session.status_values()
        if self.error:
            level, message = status.ERROR, self.error
        elif self.session.goal is None:
            level, message = status.OK, 'waiting for a goal'
        elif self.session.route is None:
            level, message = status.WARN, 'goal set, waiting for a localisation pose'
        else:
            level, message = status.OK, f'{values["intention"]}, {values["distance_left_m"]} m left'
        self.status_pub.publish(status.make_status(self, level, message, values))


def _point(x: float, y: float) -> Point:
    """A geometry_msgs/Point in the plane."""
    return Point(x=float(x), y=float(y), z=0.0)


def _headings(path) -> list[float]:
    """Direction of travel at each vertex (the last repeats the one before)."""
    if len(path) < 2:
        return [0.0] * len(path)
    steps = np.diff(path, axis=0)
    yaw = np.arctan2(steps[:, 1], steps[:, 0])
    return [*yaw.tolist(), float(yaw[-1])]


def main(args: list[str] | None = None) -> int:
    """Entry point of the planner_node executable."""
    return run_node(PlannerNode, args)


if __name__ == '__main__':
    sys.exit(main())
