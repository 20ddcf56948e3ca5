"""The controllers under test as drivers: one observation in, one velocity command out."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.baselines.config import BaselineConfig, make_baseline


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
    """A learned controller from a checkpoint (DLM words or LPE images), through load_policy."""

    def __init__(self, name: str, checkpoint: Path):
        from intentionnet_controller import load_policy

        self.name = name
        self.policy = load_policy(checkpoint)
        self.lpe = getattr(self.policy, 'intention_kind', 'dlm') == 'lpe'
        self.needs = frozenset({'images', 'lpe'} if self.lpe else {'images'})

    def reset(self) -> None:
        """A new trial: clear the recurrent memories."""
        self.policy.reset()

    def intervened(self, pose: Pose2D) -> None:
        """The scene jumped: the memories no longer describe it."""
        del pose
        self.policy.reset()

    def act(self, obs: Observation) -> tuple[float, float]:
        """One policy step on the three cameras and the intention."""
        return self.policy.step(obs.images, obs.lpe if self.lpe else obs.word)
