"""Watches a running stack for the operator: progress, interventions, the run log; no control of its own."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry, Path
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import String

from intentionnet_bringup.run_log import RunLog
from intentionnet_common.geometry import Pose2D
from intentionnet_common.messages import pose2d_from_msg, set_pose, stamp_seconds
from intentionnet_common.status import status_values
from intentionnet_eval.intervention import InterventionMonitor, InterventionPolicy, ProgressWatch

LANDED_JUMP_M = 0.5     # an odometry step this long after an intervention is the robot landing
CARRY_TIMEOUT_S = 2.0   # no such step within this (a short move): the odometry took it as walked
COLLISION_REPORT_S = 1.5  # the bridge counts collisions in its ~1 Hz status: one may come after its intervention
TRANSFER_M = 1.5        # an intervention this close to the end of a layer's path goes on through its Exit


def through_exit(plan: list[tuple[str, np.ndarray]], layer: str, path_end: np.ndarray, reset: Pose2D,
                 policy: InterventionPolicy) -> tuple[str, Pose2D]:
    """Where an intervention puts the robot: at the end of a layer's path (a door it would not walk through, or
    one the planner believes already passed) the operator takes it through the Exit onto the next layer's path."""
    if math.dist((reset.x, reset.y), path_end) > TRANSFER_M:
        return layer, reset
    layers = [name for name, _ in plan]
    index = layers.index(layer) + 1 if layer in layers else 0   # absent: the planner believes it has left
    if index >= len(layers) or layers[index] == layer:
        return layer, reset
    next_layer, path = plan[index]
    return next_layer, InterventionMonitor(path, policy).reset_pose(path[0], ahead_m=0.5)


@dataclass
class Progress:
    """The live line of the terminal."""

    distance_left_m: float | None = None
    intention: str = '-'
    mode: str = '-'
    speed_mps: float = 0.0
    sim_time_s: float = 0.0
    collisions: int = 0

    def line(self, elapsed_s: float, interventions: int) -> str:
        """One terminal line; fixed width so it overwrites itself cleanly."""
        left = f'{self.distance_left_m:7.1f} m' if self.distance_left_m is not None else '      ? m'
        return (f'left {left} | intention {self.intention:7s} | loc {self.mode:8s} | '
                f'{self.speed_mps:4.2f} m/s | wall {elapsed_s:6.1f} s | sim {self.sim_time_s:6.1f} s | '
                f'interventions {interventions}')


def belief_after_move(estimate: Pose2D, odom_before: Pose2D, odom_after: Pose2D) -> Pose2D:
    """The belief moved as the odometry says the robot was: as if walked, so the localiser's error stays."""
    return estimate.compose(odom_before.between(odom_after))


class StackMonitor:
    """Subscribes what a run needs for its report; resets the robot onto the route when it is stuck."""

    def __init__(self, node, policy: InterventionPolicy, intervene: bool = True):
        self.node = node
        self.log = RunLog()
        self.progress = Progress()
        self.policy = policy
        self.intervene = intervene
        self.monitors: dict[str, InterventionMonitor] = {}
        self.progress_watch = ProgressWatch(policy)
        self.started = time.monotonic()
        self._collisions_seen = 0
        self._settled_s = 0.0   # collisions reported before this sim time happened before the last intervention
        self._estimate: tuple[str, Pose2D] | None = None
        self._position_std_m = 1.0
        self._odom: Pose2D | None = None
        self._carry_until_s: float | None = None   # an intervention was sent: its odometry jump is still to come
        self._plan_layers: list[tuple[str, np.ndarray]] = []   # the latest plan, piece by piece
        self.teleport_pub = node.create_publisher(PoseStamped, 'sim/teleport', 10)
        self.initial_pose_pub = node.create_publisher(PoseWithCovarianceStamped, 'initialpose', 10)
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(Odometry, 'sim/ground_truth', self.on_truth, 50)
        node.create_subscription(Odometry, 'odom', self.on_odometry, 50)
        node.create_subscription(PoseStamped, 'localisation/pose', self.on_estimate, 50)
        node.create_subscription(Twist, 'cmd_vel', self.on_command, 50)
        node.create_subscription(String, 'intention/dlm', self.on_intention, 10)
        node.create_subscription(String, 'localisation/mode', self.on_mode, latched)
        node.create_subscription(Path, 'plan/path', self.on_path, latched)
        node.create_subscription(DiagnosticArray, 'planner/status', self.on_planner_status, 10)
        node.create_subscription(DiagnosticArray, 'bridge/status', self.on_bridge_status, 10)
        node.create_subscription(DiagnosticArray, 'localiser/status', self.on_localiser_status, 10)

    def on_truth(self, msg: Odometry) -> None:
        """Record the true pose, and intervene when the rule says so."""
        t = stamp_seconds(msg.header.stamp)
        layer, pose = msg.header.frame_id, pose2d_from_msg(msg.pose.pose)
        self.log.add_truth(t, layer, pose.x, pose.y)
        self.progress.sim_time_s = t
        self.progress.speed_mps = abs(msg.twist.twist.linear.x)
        collided = self.progress.collisions > self._collisions_seen
        if collided:
            self._collisions_seen = self.progress.collisions
            self.log.collisions.append((t, layer, pose.x, pose.y))
            collided = t >= self._settled_s
        monitor = self.monitors.get(layer)
        if monitor is None or not self.intervene:
            return
        lost = self.progress_watch.update(t, self.progress.distance_left_m)
        reset = monitor.update(t, pose, collided, lost)
        if reset is not None:
            self.progress_watch.restart()
            self.log.interventions.append((t, layer, pose.x, pose.y))
            self._carry_until_s = t + CARRY_TIMEOUT_S
            self._settled_s = t + COLLISION_REPORT_S
            self.teleport(*through_exit(self._plan_layers, layer, monitor.path[-1], reset, self.policy))

    def on_odometry(self, msg: Odometry) -> None:
        """After an intervention, tell the localiser to take the odometry's jump as walked.

        The simulated odometry sees the move, but a jump that long reads to the localiser as an odometry reset,
        which keeps the pose where it was (and its heading, though the robot was turned)."""
        pose = pose2d_from_msg(msg.pose.pose)
        before, self._odom = self._odom, pose
        if self._carry_until_s is None or before is None:
            return
        if stamp_seconds(msg.header.stamp) > self._carry_until_s:
            self._carry_until_s = None  # a short move: the odometry took it as walked
        elif math.dist((pose.x, pose.y), (before.x, before.y)) > LANDED_JUMP_M and self._estimate is not None:
            self._carry_until_s = None
            self._send_belief(msg, belief_after_move(self._estimate[1], before, pose))

    def _send_belief(self, odometry: Odometry, belief: Pose2D) -> None:
        """`initialpose` in the estimate's layer, holding at the jump's odometry stamp, with the current sigma."""
        out = PoseWithCovarianceStamped()
        out.header.frame_id, out.header.stamp = self._estimate[0], odometry.header.stamp
        set_pose(out.pose.pose, belief)
        out.pose.covariance[0] = out.pose.covariance[7] = self._position_std_m ** 2
        self.initial_pose_pub.publish(out)

    def teleport(self, layer: str, pose: Pose2D) -> None:
        """Move the robot back onto the route (the paper's human intervention)."""
        msg = PoseStamped()
        msg.header.frame_id = layer
        msg.header.stamp = self.node.get_clock().now().to_msg()
        set_pose(msg.pose, pose)
        self.teleport_pub.publish(msg)

    def on_estimate(self, msg: PoseStamped) -> None:
        """The localiser's belief, for drift."""
        t = stamp_seconds(msg.header.stamp)
        self.log.estimate.append((t, msg.header.frame_id, msg.pose.position.x, msg.pose.position.y))
        self._estimate = (msg.header.frame_id, pose2d_from_msg(msg.pose))

    def on_command(self, msg: Twist) -> None:
        """Commands, for smoothness (stamped with the last sim time seen)."""
        self.log.commands.append((self.progress.sim_time_s, msg.linear.x, msg.angular.z))

    def on_intention(self, msg: String) -> None:
        """Where the intention changed."""
        self.progress.intention = msg.data
        self.log.add_intention(self.progress.sim_time_s, msg.data)

    def on_mode(self, msg: String) -> None:
        """GPS or odometry."""
        self.progress.mode = msg.data

    def on_path(self, msg: Path) -> None:
        """The planned route, split per layer (each pose carries its layer in its frame_id)."""
        self.log.planned.clear()
        pieces: list[tuple[str, list[tuple[float, float]]]] = []
        for stamped in msg.poses:
            layer = stamped.header.frame_id or msg.header.frame_id
            if not pieces or pieces[-1][0] != layer:
                pieces.append((layer, []))
            pieces[-1][1].append((stamped.pose.position.x, stamped.pose.position.y))
        self._plan_layers = [(layer, np.array(points)) for layer, points in pieces if len(points) >= 2]
        # A layer the new plan leaves out keeps its monitor: the robot may still be there though the planner
        # believes it has left (a door called early by a drifted estimate), and an operator would still step in.
        for layer, points in pieces:
            polyline = np.array(points)
            self.log.planned[layer].append(polyline)
            if len(polyline) >= 2:
                merged = np.concatenate(self.log.planned[layer]) if len(self.log.planned[layer]) > 1 else polyline
                self.monitors[layer] = InterventionMonitor(merged, self.policy)

    def on_planner_status(self, msg: DiagnosticArray) -> None:
        """Distance left along the route."""
        value = status_values(msg).get('distance_left_m')
        if value not in (None, '', 'nan'):
            self.progress.distance_left_m = float(value)

    def on_bridge_status(self, msg: DiagnosticArray) -> None:
        """The simulator's collision counter."""
        value = status_values(msg).get('collisions')
        if value:
            self.progress.collisions = int(value)

    def on_localiser_status(self, msg: DiagnosticArray) -> None:
        """The localiser's position uncertainty, kept through an intervention."""
        value = status_values(msg).get('position_std_m')
        if value not in (None, '', 'inf', 'nan'):
            self._position_std_m = float(value)

    def status_line(self) -> str:
        """The live progress line."""
        return self.progress.line(time.monotonic() - self.started, len(self.log.interventions))
