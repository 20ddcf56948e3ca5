"""What the controller node decides, without ROS: step the policy, or command zero and say why."""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from intentionnet_common.intention_rule import decode_rule, rule_differences

TURN_SIDES = {'left': 1.0, 'right': -1.0}   # REP 103: positive yaw rate turns left


def on_the_spot_if_tight(linear: float, angular: float, tight_arc_radius_m: float) -> float:
    """The forward speed to execute: creeping forward on an arc tighter than tight_arc_radius_m swings the long body
    into the wall it turns by, so such an arc is turned on the spot, as the expert turns round."""
    return 0.0 if abs(linear) < tight_arc_radius_m * abs(angular) else linear


@dataclass
class Command:
    """A velocity to publish and, for one the network did not give (zero or a turn round), the reason."""

    linear: float
    angular: float
    reason: str = ''


@dataclass
class ControllerCore:
    """Watchdog and stride logic around a Policy (anything with step/reset/intention_kind)."""

    policy: Any
    camera_timeout_s: float
    intention_timeout_s: float     # 0: an intention never goes stale (latched)
    frame_stride: int = 1          # run the network on every n-th frame, repeat its command in between
    trained_rule: dict | None = None   # the DLM rule its training words were issued under (None: not recorded)
    rule_conflict: str = ''        # why the planner's rule is not that one ('' while none is known to differ)
    rule_required: bool = False    # a checkpoint that records its rule waits for one (planner's or operator's)
    rule_known: bool = False       # an intention/rule message has arrived
    tight_arc_radius_m: float = 0.0   # an arc tighter than this is turned on the spot (0: commands as the net says)
    turn_round_radps: float = 0.0  # while the planner turns the robot round: on the spot at this rate (0: the net)
    turning_round: bool = False    # the planner's left / right means "turn round towards the route behind you"
    planner_word: str | None = None   # beside an LPE image, the planner's DLM word: the side of a turn round
    intention: Any = None
    intention_time: float = -math.inf
    frame_time: float = -math.inf
    frames: int = 0
    steps: int = 0
    step_ms: float = 0.0
    last: Command = field(default_factory=lambda: Command(0.0, 0.0, 'no intention yet'))
    overrides: Counter = field(default_factory=Counter)   # commands the network did not give, by reason
    _memory_fresh: bool = True

    def __post_init__(self) -> None:
        """An LPE policy is steered by the image, not by the words: the DLM rule its recordings were made under
        does not bear on it (beside an image a word only gives a turn round's side), so it is not checked."""
        if getattr(self.policy, 'intention_kind', 'dlm') == 'lpe':
            self.trained_rule = None

    def on_intention(self, value: Any, now: float) -> None:
        """A new intention (DLM word or LPE image)."""
        self.intention, self.intention_time = value, now

    def on_rule(self, rule: dict[str, Any]) -> None:
        """The rule the planner issues its words under: under another one than its data's, the policy would turn at
        other moments than it learned, so it does not drive."""
        differences = [] if self.trained_rule is None else rule_differences(self.trained_rule, rule)
        self.rule_conflict = '; '.join(differences)
        self.rule_known = True

    def on_rule_message(self, text: str) -> None:
        """An `intention/rule` message: an unreadable one is a conflict too, so the policy does not drive."""
        try:
            rule = decode_rule(text)
        except ValueError as exc:
            self.rule_conflict = f'unreadable ({exc})'
            return
        self.on_rule(rule)

    def on_turn_round(self, turning: bool) -> None:
        """Whether the planner's left / right is a turn round (the robot faces away from the route) rather than a
        turn at a junction ahead: the one word means both, and a net that learnt to stand and turn for the first
        also spins at junctions."""
        self.turning_round = turning

    def on_planner_word(self, word: str) -> None:
        """The planner's DLM word while an LPE policy drives: an LPE image has no side to turn round to, the word
        has."""
        self.planner_word = word

    def _override(self, reason: str, angular: float = 0.0) -> Command:
        """A command the network did not give (zero, or a turn on the spot); memories are cleared so a resumed run
        starts from a clean history."""
        if not self._memory_fresh:
            self.policy.reset()
            self._memory_fresh = True
        self.overrides[reason] += 1
        self.last = Command(0.0, angular, reason)
        return self.last

    def on_frame(self, images: tuple, now: float) -> Command:
        """A synchronised camera set: the command to publish for it."""
        self.frame_time = now
        self.frames += 1
        if self.rule_conflict:
            return self._override('intention rule differs')
        if self.rule_required and self.trained_rule is not None and not self.rule_known:
            return self._override('no intention rule yet')
        if self.intention is None:
            return self._override('no intention yet')
        if self.intention_timeout_s > 0 and now - self.intention_time > self.intention_timeout_s:
            return self._override('intention stale')
        word = self.intention if isinstance(self.intention, str) else None   # None: an LPE image
        if word == 'stop':
            return self._override('stop')
        side = self.planner_word if word is None else word
        if self.turning_round and self.turn_round_radps > 0 and side in TURN_SIDES:
            return self._override('turning round', TURN_SIDES[side] * self.turn_round_radps)
        if self.last.reason or (self.frames - 1) % self.frame_stride == 0:
            started = time.perf_counter()
            linear, angular = self.policy.step(images, self.intention)
            self.step_ms = (time.perf_counter() - started) * 1000.0
            self.steps += 1
            self._memory_fresh = False
            if not (math.isfinite(linear) and math.isfinite(angular)):
                return self._override('non-finite output')
            self.last = Command(on_the_spot_if_tight(linear, angular, self.tight_arc_radius_m), angular)
        return self.last

    def drive(self, images: tuple, word: str, lpe: Any, turning_round: bool, now: float) -> Command:
        """One step driven synchronously (an evaluation's loop), fed as the node's callbacks feed it: the planner's
        word (the intention of a DLM policy, a turn round's side beside an LPE image), its turn-round flag, the
        cameras."""
        if getattr(self.policy, 'intention_kind', 'dlm') == 'lpe':
            self.on_intention(lpe, now)
            self.on_planner_word(word)
        else:
            self.on_intention(word, now)
        self.on_turn_round(turning_round)
        return self.on_frame(images, now)

    def watchdog(self, now: float) -> Command | None:
        """Called at a fixed rate: a zero command while the cameras are stale, else None."""
        if now - self.frame_time > self.camera_timeout_s:
            return self._override('cameras stale')
        return None

    def status(self) -> tuple[str, dict[str, Any]]:
        """A one-line state and the values for the status message."""
        state = self.last.reason or 'driving'
        return state, {'state': state, 'frames': self.frames, 'steps': self.steps, 'step_ms': round(self.step_ms, 2),
                       'linear_mps': round(self.last.linear, 3), 'angular_radps': round(self.last.angular, 3),
                       'intention': self.intention if isinstance(self.intention, str) else 'lpe image',
                       **({'rule_differences': self.rule_conflict} if self.rule_conflict else {}),
                       **{f'override_{k.replace(" ", "_")}': v for k, v in self.overrides.items()}}


def core_for(policy: Any, params: dict[str, Any]) -> ControllerCore:
    """The core the controller node runs `policy` in under its parameters (controller_params.PARAMS' names)."""
    dataset = policy.metadata.get('dataset', {})
    return ControllerCore(policy, params['camera_timeout_s'], params['intention_timeout_s'],
                          params['frame_stride'] or int(dataset.get('frame_stride', 1)),
                          trained_rule=dataset.get('intention_rule'), rule_required=params['require_intention_rule'],
                          tight_arc_radius_m=params['tight_arc_radius_m'], turn_round_radps=params['turn_round_radps'])
