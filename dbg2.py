import numpy as np
from pathlib import Path
from intentionnet_common.geometry import Pose2D
from intentionnet_eval.suites import maps
from intentionnet_eval.suites.config import load_eval_config
from intentionnet_eval.suites.common import make_context
from intentionnet_eval.suites.routes import single_layer_route
from intentionnet_eval.suites.closed_loop import PlannerSide, ReferenceLeg, TruthLocalisation, run_trial
ROOT = Path('/work/main')
ctx = make_context('controllers', load_eval_config(None, ROOT), ROOT, 0, True, None, Path('/tmp/s28/x'))
grid = maps.Canvas(26.0, 6.0).room(1.0, 1.5, 25.0, 4.5).grid('dead_end')
reference = np.array([[3.0, 3.0], [22.0, 3.0], [8.0, 3.0]])
planner = PlannerSide(single_layer_route('dead_end', reference, ctx.planner_config()), {'dead_end': grid}, ctx.planner_config())
print([ (l.path[0], l.path[-1], len(l.path)) for l in planner.route.legs])
sim = ctx.sim(grid, None, 0)
d = ctx.driver('pid')
orig = d.act
log = []
def act(obs):
    out = orig(obs); log.append((round(obs.time_s,1), obs.word, round(obs.pose.x,2), round(obs.pose.y,2), round(obs.pose.yaw,2), out)); return out
d.act = act
r = run_trial(sim, planner, [ReferenceLeg('dead_end', reference)], Pose2D(3.0, 3.0, 0.0), d, TruthLocalisation(), ctx.trial_settings(), noise_seed=[0, 0])
print(r.metrics, r.reached)
for x in log[::20]: print(x)
