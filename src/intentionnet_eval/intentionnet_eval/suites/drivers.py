"""The controllers under test as drivers: one observation in, one velocity command out."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.baselines.config import BaselineConfig, make_baseline
from intentionnet_eval.suites.common import UnavailableError


@dataclass(frozen=True)
class Observation:
    """What a controller may use at one step; fields a driver does not need are None (not computed)."""

    time_s: float
    dt: float
    layer: str                       # the believed layer (planner's map id or utm)
    pose: Pose2D                     # the believed pose in that layer's planner frame
    word: str                        # the DLM intention from the planner's tracker
    leg_path: np.ndarray             # the planned path of the leg being walked (planner frame)
    images: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    lpe: np.ndarray | None = None
    scan: tuple[np.ndarray, np.ndarray] | None = None
    turning_round: bool = False      # the tracker's left / right means "turn round towards the route behind you"


def scan_of(sim) -> tuple[np.ndarray, np.ndarray]:
    """The simulator's 2D scan as the (angles, ranges) a driver's observation carries."""
    reading = sim.scan()
    return reading.angle_min + reading.angle_increment * np.arange(len(reading.ranges)), reading.ranges


class BaselineDriver:
    """PID or DWA following the planned path of the current leg from the believed pose."""

    def __init__(self, method: str, config: BaselineConfig):
        self.name = method
        self.controller = make_baseline(config, method)
        self.needs = frozenset({'scan'} if method == 'dwa' else set())
        self._path_key: bytes | None = None

    def reset(self) -> None:
        """A new trial."""
        self._path_key = None
        self.controller.reset()

    def intervened(self, pose: Pose2D) -> None:
        """The robot was put back by hand: forget the command, find the path again from here."""
        self.controller.reset()
        if self.controller.follower is not None:
            self.controller.follower.relocate(pose.x, pose.y)

    def act(self, obs: Observation) -> tuple[float, float]:
        """Stop on `stop`; otherwise track the leg's path."""
        key = obs.leg_path.tobytes()
        if key != self._path_key:
            self.controller.set_path(obs.leg_path)
            self.controller.follower.relocate(obs.pose.x, obs.pose.y)
            self._path_key = key
        if obs.word == 'stop' and self.controller.arrived(obs.pose):
            return 0.0, 0.0
        return self.controller.step(obs.pose, obs.dt, obs.scan)


class PolicyDriver:
    """A learned controller from a checkpoint (DLM words or LPE images), through load_policy, run as the controller
    node runs it under its parameter file (mirror averaging, turning round on the spot, tight arcs, `stop`)."""

    def __init__(self, name: str, checkpoint: Path, node_params: Path, planner_rule: dict):
        from intentionnet_controller import load_policy
        from intentionnet_eval.suites.config import node_params as read_node_params

        self.name = name
        self.params = read_node_params(node_params)
        self.policy = load_policy(checkpoint, 'cpu', self.params['mirror_average'])
        self.planner_rule = planner_rule
        self.lpe = self.policy.intention_kind == 'lpe'
        self.needs = frozenset({'images', 'lpe'} if self.lpe else {'images'})
        self.reset()
        if self.core.rule_conflict:
            raise UnavailableError(f'{checkpoint}: the controller node would not drive it, its DLM rule is not the '
                                   f'planner\'s ({self.core.rule_conflict})')

    def reset(self) -> None:
        """A new trial: a fresh core (no intention, no command yet) and clear recurrent memories."""
        from intentionnet_controller.controller_core import core_for

        self.policy.reset()
        self.core = core_for(self.policy, self.params)
        self.core.on_rule(self.planner_rule)

    def intervened(self, pose: Pose2D) -> None:
        """The scene jumped: the memories no longer describe it."""
        del pose
        self.policy.reset()

    def act(self, obs: Observation) -> tuple[float, float]:
        """One step of the node's core on the three cameras, the planner's word and LPE image."""
        command = self.core.drive(obs.images, obs.word, obs.lpe, obs.turning_round, obs.time_s)
        return command.linear, command.angular
