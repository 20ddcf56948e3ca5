"""Drive the running stack to a goal and judge the run: the loop shared by `demo` and `navigate`."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from intentionnet_bringup.session import StackSession
from intentionnet_bringup.stack_monitor import StackMonitor
from intentionnet_eval.intervention import reached


@dataclass(frozen=True)
class Goal:
    """Where to go: a layer (local map id or `utm`) and metres in it, plus how close counts."""

    layer: str
    x: float
    y: float
    tolerance_m: float


@dataclass
class Outcome:
    """How a drive ended."""

    success: bool
    reason: str


def send_goal(session: StackSession, goal: Goal, timeout_s: float = 30.0) -> None:
    """Publish the goal once, as soon as the planner subscribes: the topic is reliable, so one message arrives."""
    from geometry_msgs.msg import PoseStamped
    publisher = session.node.create_publisher(PoseStamped, 'goal', 10)
    msg = PoseStamped()
    msg.header.frame_id = goal.layer
    msg.pose.position.x, msg.pose.position.y = goal.x, goal.y
    msg.pose.orientation.w = 1.0
    deadline = time.monotonic() + timeout_s
    while publisher.get_subscription_count() == 0:
        if time.monotonic() > deadline or not session.healthy():
            raise RuntimeError('the planner never subscribed to "goal"')
        session.spin_once(0.05)
    msg.header.stamp = session.node.get_clock().now().to_msg()
    publisher.publish(msg)


def drive(session: StackSession, monitor: StackMonitor, goal: Goal, sim_timeout_s: float,
          use_truth: bool, site=None) -> Outcome:
    """Spin until the robot is at the goal, time runs out, a node fails or the user interrupts."""
    send_goal(session, goal)
    interactive = sys.stderr.isatty()
    last_print = 0.0
    while True:
        if not session.healthy():
            reason = 'interrupted by the user' if session.interrupted else session.orchestrator.failure
            return Outcome(False, reason or 'the stack stopped')
        session.spin_once(0.05)
        now = time.monotonic()
        if now - last_print > (0.5 if interactive else 10.0):
            last_print = now
            print(('\r' if interactive else '') + monitor.status_line(), end='' if interactive else '\n',
                  file=sys.stderr, flush=True)
        if at_goal(monitor, goal, use_truth, site):
            return Outcome(True, 'reached the goal')
        if monitor.progress.sim_time_s > sim_timeout_s:
            return Outcome(False, f'timed out after {sim_timeout_s:.0f} s of simulated time')


def at_goal(monitor: StackMonitor, goal: Goal, use_truth: bool, site=None) -> bool:
    """The true pose (simulation) or the estimate (real robot) within tolerance, in the goal's layer,
    and on a floor plan with no wall in between (a room next to the goal corridor is not the goal)."""
    samples = monitor.log.truth if use_truth else monitor.log.estimate
    if not samples:
        return False
    _, layer, x, y = samples[-1]
    if layer != goal.layer:
        return False
    local_map = getattr(site, 'local_maps', {}).get(layer)
    return reached((x, y), (goal.x, goal.y), goal.tolerance_m, local_map.grid if local_map else None)


def write_results(run_dir: Path, site, monitor: StackMonitor, outcome: Outcome, extra: dict,
                  title: str) -> dict:
    """metrics.json, run_log.json and report.png in the run folder; returns the metrics."""
    from intentionnet_bringup.report import draw_report
    metrics = {**monitor.log.metrics(outcome.success).to_dict(), 'reason': outcome.reason,
               'collisions': len(monitor.log.collisions), **extra}
    (run_dir / 'metrics.json').write_text(json.dumps(metrics, indent=2))
    monitor.log.save(run_dir / 'run_log.json')
    draw_report(site, monitor.log, run_dir / 'report.png', title)
    return metrics
