"""Table 2: an adversarial pedestrian in a 2.5 m corridor, and low bins in the cameras' blind spot."""

from __future__ import annotations

from typing import Any

import numpy as np

from intentionnet_eval.suites.common import (
    LABELS,
    SuiteContext,
    cell,
    markdown_table,
    run_rows,
    save_results,
    start_pose,
    unavailable_notes,
)

# Table 2 of the paper (real Spot, N = 10): success rate (%) and average interventions per trial.
PAPER = {'pedestrian': {'dlm': (90, 0.2), 'human': (90, 0.2)}, 'bins': {'dlm': (90, 0.1), 'human': (90, 0.1)}}
START_X = 3.0


def run(ctx: SuiteContext) -> dict[str, Any]:
    """Both scenarios, every controller, N trials."""
    from intentionnet_eval.suites.agents import AdversarialPedestrian, BinRow, BinSettings, PedestrianSettings
    from intentionnet_eval.suites.closed_loop import PlannerSide, ReferenceLeg, TruthLocalisation, run_trial
    from intentionnet_eval.suites.maps import corridor
    from intentionnet_eval.suites.plots import Panel, trajectories, trial_bars
    from intentionnet_eval.suites.routes import plan_through, single_layer_route

    section = ctx.config['scenarios']
    settings, planner_config = ctx.trial_settings(), ctx.planner_config()
    task = corridor(section['corridor_length_m'])
    centre_y = task.waypoints[0][1]
    path = plan_through(task.grid, ((START_X, centre_y), task.waypoints[1]), planner_config)
    layer = task.grid.map_id
    planner = PlannerSide(single_layer_route(layer, path, planner_config), {layer: task.grid}, planner_config)
    park = (1.25, centre_y)
    scenarios = {
        'pedestrian': (lambda: AdversarialPedestrian(PedestrianSettings(attempts=section['pedestrian_attempts']),
                                                     START_X, centre_y, park),
                       {'obstacles': [AdversarialPedestrian.scenario_entry(park)]}),
        'bins': (lambda: BinRow(BinSettings(count=section['bins']), START_X, centre_y), None),
    }
    rows, panels = [], []
    for name, (make_agent, scenario) in scenarios.items():
        agent = make_agent()
        sim = ctx.sim(task.world_grid, scenario or {'obstacles': agent.scenario_entries()}, ctx.seed)

        def trial(driver, index, sim=sim, agent=agent):
            start = start_pose(path, np.random.default_rng([ctx.seed, index]), jitter=index > 0)
            return run_trial(sim, planner, [ReferenceLeg(layer, path)], start, driver, TruthLocalisation(),
                             settings, agents=[agent], noise_seed=[ctx.seed, index])

        scenario_rows, traces = run_rows(ctx, {'scenario': name}, section['controllers'], trial, name)
        for r in scenario_rows:
            if r['available']:
                r.update(_success_rate(name, r['trials_detail']))
        rows += scenario_rows
        panels.append(Panel(f'{name}: {task.description}', task.grid, path, traces))
        sim.close()
    figures = {'trajectories': trajectories(panels, columns=1),
               'interventions': trial_bars(list(scenarios), {c: [[t.metrics.interventions for t in p.traces.get(c, [])]
                                                                  for p in panels] for c in section['controllers']},
                                           'interventions per trial', 'Table 2: interventions per trial')}
    markdown = table(rows, section['controllers'])
    out = save_results(ctx, rows, markdown, figures, {'paper': PAPER})
    return {'rows': rows, 'markdown': markdown, 'out_dir': str(out)}


def _success_rate(scenario: str, trials: list[dict[str, Any]]) -> dict[str, Any]:
    """The paper's SR: the share of blocking attempts (or bins) the robot got past without touching."""
    met, avoided = ('blocking_attempts', 'blocks_avoided') if scenario == 'pedestrian' else ('bins', 'bins_avoided')
    total = sum(t[met] for t in trials)
    return {'events': total, 'events_avoided': sum(t[avoided] for t in trials),
            'event_success_rate': sum(t[avoided] for t in trials) / total if total else None}


def table(rows: list[dict[str, Any]], controllers: list[str]) -> str:
    """The paper's layout: per controller, SR (%) and Avg. Int. for each scenario; the paper's rows below."""
    by_key = {(r['scenario'], r['controller']): r for r in rows}
    header = ['Model', 'Pedestrian SR (%)', 'Pedestrian Avg. Int.', 'Bins SR (%)', 'Bins Avg. Int.']
    lines = []
    for controller in controllers:
        line = [LABELS[controller] + ' (ours)']
        for scenario in ('pedestrian', 'bins'):
            r = by_key.get((scenario, controller))
            if r is None or not r['available']:
                line += ['n/a', 'n/a']
                continue
            rate = r['event_success_rate']
            line += [f'{cell(None if rate is None else 100 * rate, 0)} ({r["events_avoided"]}/{r["events"]})',
                     cell(r['mean_interventions'], 1)]
        lines.append(line)
    for who, label in (('dlm', 'DECISION (paper)'), ('human', 'Human (paper)')):
        lines.append([label] + [str(v) for s in ('pedestrian', 'bins') for v in PAPER[s][who]])
    return ('### Table 2: challenging scenarios (ours, and the paper\'s real-world numbers)\n\n'
            + markdown_table(header, lines)
            + '\nSR: share of blocking attempts / bins passed without touching, over all trials; Avg. Int.: mean '
              'interventions per trial. The bins are 20 cm tall: the cameras (0.6 m up) lose them under ~0.9 m; '
              'the scan (0.3 m up) does not see height, so DWA sees them.\n' + unavailable_notes(rows))
