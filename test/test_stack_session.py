"""The simulated stack (bridge, recorder, localiser, planner, mux) starts on its status topics, plans, records,
and stops in order with clean exits and no process left behind."""

import os
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader

from intentionnet_bringup.drive import Goal, send_goal
from intentionnet_bringup.profile import load_profile
from intentionnet_bringup.session import StackSession
from intentionnet_bringup.stack_monitor import StackMonitor
from intentionnet_common.testing import RecorderCounts, wait_for
from intentionnet_eval.intervention import InterventionPolicy

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / 'maps' / 'demo_campus'
RECORDED = ('/camera/left/image_raw', '/camera/center/image_raw', '/camera/right/image_raw', '/odom',
            '/intention/dlm', '/localisation/pose', '/sim/ground_truth')


@pytest.fixture
def profile_without_controller(tmp_path):
    profile = yaml.safe_load((ROOT / 'config' / 'profiles' / 'sim.yaml').read_text())
    profile['nodes'] = [n for n in profile['nodes'] if n['name'] != 'controller']
    path = tmp_path / 'profile.yaml'
    path.write_text(yaml.safe_dump(profile))
    return load_profile(path, ROOT)


def test_stack_plans_records_and_stops_in_order(profile_without_controller, tmp_path):
    run_dir = tmp_path / 'run'
    start = {'initial_layer': 'lab_l2', 'initial_x': 12.0, 'initial_y': 19.5, 'initial_yaw': 0.0}
    overrides = {'bridge': {'site': str(SITE), 'start': 'lab_l2:12.0,19.5,0.0'},
                 'localiser': {**start, 'utm_epsg': 32616, 'site_bundle': str(SITE)},
                 'planner': {'site': str(SITE)}, 'recorder': {'output': str(run_dir / 'bag')}}
    with StackSession(profile_without_controller, run_dir, overrides) as session:
        monitor = StackMonitor(session.node, InterventionPolicy(), intervene=False)
        recorder = RecorderCounts(session.node)
        send_goal(session, Goal('lab_l2', 29.3, 33.0, 2.0))
        wait_for(lambda: monitor.log.planned and monitor.progress.distance_left_m is not None
                 and monitor.log.estimate and monitor.log.truth, 60.0, 'a plan, a pose estimate and ground truth',
                 poll=session.spin_once)
        wait_for(lambda: monitor.progress.mode == 'odometry', 10.0, 'odometry mode indoors', poll=session.spin_once)
        # The recorder subscribes to each topic once it is discovered: on a loaded machine the planner's come late.
        wait_for(lambda: all(recorder.written(t) > 0 for t in RECORDED), 60.0,
                 f'the recorder to report messages on {RECORDED}', poll=session.spin_once)
        pids = [n.process.pid for n in session.orchestrator.nodes]
        assert session.healthy()
    assert session.clean, session.orchestrator.events
    assert [line.split(' ', 1)[1] for line in session.orchestrator.events if ' stopped ' in line] == [
        f'stopped {name} (exit code 0)' for name in ('cmd_vel_mux', 'planner', 'localiser', 'recorder', 'bridge')]
    for pid in pids:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert set(monitor.log.planned) == {'lab_l2'}
    assert 25.0 < monitor.progress.distance_left_m < 35.0
    with AnyReader([run_dir / 'bag']) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    for topic in RECORDED:
        assert counts.get(topic, 0) > 0, f'{topic} not recorded: {counts}'
