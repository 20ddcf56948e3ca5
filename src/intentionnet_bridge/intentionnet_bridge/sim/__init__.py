"""MuJoCo simulation of the Spot without ROS: worlds from floor plans and sites, the robot and its sensors."""

import os

os.environ.setdefault('MUJOCO_GL', 'egl')  # headless rendering unless the caller chose another backend

from intentionnet_bridge.sim.scenario import Obstacle, load_scenario
from intentionnet_bridge.sim.sensors import GpsFix, GpsReference
from intentionnet_bridge.sim.spot_sim import SIM_DEFAULTS, Scan, SpotSim, StepInfo
from intentionnet_bridge.sim.world import WORLD_DEFAULTS, Layer, SimWorld, WorldError

__all__ = ['SIM_DEFAULTS', 'WORLD_DEFAULTS', 'GpsFix', 'GpsReference', 'Layer', 'Obstacle', 'Scan', 'SimWorld',
           'SpotSim', 'StepInfo', 'WorldError', 'load_scenario']
