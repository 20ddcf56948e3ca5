"""The main job end to end: `intentionnet demo --route short` drives the simulated Spot with the shipped
DECISION checkpoint to the goal, and its run folder holds the report, the metrics and a readable bag."""

import json
import os
import subprocess
import sys
from pathlib import Path

from rosbags.highlevel import AnyReader

ROOT = Path(__file__).resolve().parents[1]


def test_demo_short_route_succeeds_with_the_shipped_checkpoint(tmp_path):
    env = {**os.environ, 'INTENTIONNET_ROOT': str(ROOT), 'INTENTIONNET_RUNS': str(tmp_path)}
    result = subprocess.run([sys.executable, '-m', 'intentionnet_bringup.cli', 'demo', '--route', 'short', '--json'],
                            cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    metrics = json.loads(result.stdout)
    run_dir = Path(metrics['run_dir'])
    assert run_dir.parent == tmp_path / 'runs'
    assert metrics['success'] and metrics['clean_shutdown'] and metrics['controller'] == 'decision'
    assert metrics['checkpoint'] == 'decision_sim.pt'
    assert json.loads((run_dir / 'metrics.json').read_text()) == metrics
    assert (run_dir / 'report.png').stat().st_size > 10_000
    with AnyReader([run_dir / 'bag']) as reader:
        topics = {c.topic for c in reader.connections}
    assert {'/cmd_vel', '/intention/dlm', '/camera/center/image_raw', '/sim/ground_truth'} <= topics


def run_cli(*args):
    env = {**os.environ, 'INTENTIONNET_ROOT': str(ROOT)}
    return subprocess.run([sys.executable, '-m', 'intentionnet_bringup.cli', *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)


def test_demo_rejects_bad_places_and_a_missing_checkpoint_before_starting_anything():
    result = run_cli('demo', '--site', 'maps/demo_campus', '--start', 'lab_l2:12,19.5', '--goal', 'nowhere:1,2')
    assert result.returncode == 1 and 'unknown map "nowhere"' in result.stderr
    result = run_cli('demo', '--route', 'short', '--checkpoint', '/nonexistent/decision.pt')
    assert result.returncode == 1 and '/nonexistent/decision.pt does not exist' in result.stderr
    result = run_cli('demo', '--site', 'maps/demo_campus')
    assert result.returncode == 2 and 'needs --start and --goal' in result.stderr


def test_demo_refuses_a_checkpoint_trained_under_another_intention_rule(tmp_path):
    import torch

    payload = torch.load(ROOT / 'models' / 'decision_sim.pt', weights_only=True)
    payload['dataset']['intention_rule'] = {'max_influence_radius_m': 17.0}   # the rule of rounds 0-5
    torch.save(payload, tmp_path / 'early.pt')
    result = run_cli('demo', '--route', 'short', '--checkpoint', str(tmp_path / 'early.pt'))
    assert result.returncode == 1, result.stderr[-2000:]
    assert 'early.pt: trained on intentions issued under another rule' in result.stderr
    assert 'max_influence_radius_m: 17.0 -> 5.0' in result.stderr
