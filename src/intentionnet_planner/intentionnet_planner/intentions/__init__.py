"""Intentions: DLM words from simplified paths, the runtime tracker, LPE images."""

from intentionnet_planner.intentions.dlm import FORWARD, LEFT, RIGHT, STOP, WORDS, Intention, rdp
from intentionnet_planner.intentions.lpe import render_lpe
from intentionnet_planner.intentions.tracker import IntentionTracker, TrackerState

__all__ = ['FORWARD', 'LEFT', 'RIGHT', 'STOP', 'WORDS', 'Intention', 'IntentionTracker', 'TrackerState', 'rdp',
           'render_lpe']
