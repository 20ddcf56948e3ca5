"""Table 1: learned (DLM, LPE) against classical (PID, DWA) controllers on five hand-sketched task maps."""

from __future__ import annotations

from typing import Any

import numpy as np

from intentionnet_eval.suites.common import (
    LABELS,
    SuiteContext,
    cell,
    markdown_table,
    run_rows,
    safe_start,
    save_results,
    start_pose,
    truncate,
    unavailable_notes,
)

# Table 1 of the paper (Stage simulator, Turtlebot): interventions, execution time (s), smoothness.
PAPER = {
    'a': {'dlm': (0, 113, 0.0053), 'lpe': (0, 114, 0.0053), 'pid': (0, 105, 0.0040), 'dwa': (0, 109, 0.0039)},
    'b': {'dlm': (0, 118, 0.0074), 'lpe': (0, 128, 0.0068), 'pid': (3, 155, 0.0170), 'dwa': (0, 126, 0.0100)},
    'c': {'dlm': (0, 559, 0.0074), 'lpe': (0, 561, 0.0072), 'pid': (16, 640, 0.0150), 'dwa': (0, 565, 0.0094)},
    'd': {'dlm': (0, 237, 0.0085), 'lpe': (0, 226, 0.0066), 'pid': (5, 240, 0.0120), 'dwa': (0, 238, 0.0095)},
    'e': {'dlm': (0, 545, 0.0080), 'lpe': (0, 531, 0.0075), 'pid': (21, 546, 0.0089), 'dwa': (0, 551, 0.0084)},
}


def run(ctx: SuiteContext) -> dict[str, Any]:
    """Every task, every controller, N trials; table, trajectories, per-trial bars."""
    from intentionnet_eval.suites.closed_loop import PlannerSide, ReferenceLeg, TruthLocalisation, run_trial
    from intentionnet_eval.suites.maps import TABLE1_TASKS
    from intentionnet_eval.suites.plots import Panel, trajectories, trial_bars
    from intentionnet_eval.suites.routes import plan_through, single_layer_route

    section = ctx.config['controllers']
    settings, planner_config = ctx.trial_settings(), ctx.planner_config()
    rows, panels = [], []
    for task_name in section['tasks']:
        task = TABLE1_TASKS[task_name]()
        path = truncate(plan_through(task.grid, task.waypoints, planner_config), ctx.max_route_m())
        layer = task.grid.map_id
        planner = PlannerSide(single_layer_route(layer, path, planner_config), {layer: task.grid}, planner_config)
        sim = ctx.sim(task.world_grid, task.scenario if task.obstacles else None, ctx.seed)
        exact = start_pose(path, np.random.default_rng(0), jitter=False)

        def trial(driver, index, sim=sim, path=path, layer=layer, planner=planner, exact=exact):
            rng = np.random.default_rng([ctx.seed, index])
            start = safe_start(sim, layer, start_pose(path, rng, jitter=index > 0), exact)
            return run_trial(sim, planner, [ReferenceLeg(layer, path)], start, driver, TruthLocalisation(), settings,
                             noise_seed=[ctx.seed, index])

        task_rows, traces = run_rows(ctx, {'task': task_name, 'route_m': round(float(
            np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), 1)}, section['controllers'], trial,
            f'task ({task_name})')
        rows += task_rows
        panels.append(Panel(f'task ({task_name}): {task.description}', task.grid, path, traces))
        sim.close()
    figures = {'trajectories': trajectories(panels)} if panels else {}
    figures['interventions'] = trial_bars(
        [f'({p.title[6]})' for p in panels],
        {c: [[t.metrics.interventions for t in p.traces.get(c, [])] for p in panels] for c in section['controllers']},
        'interventions per trial', 'Table 1: interventions per trial')
    markdown = table(rows, section['controllers'])
    out = save_results(ctx, rows, markdown, figures, {'paper': PAPER})
    return {'rows': rows, 'markdown': markdown, 'out_dir': str(out)}


def table(rows: list[dict[str, Any]], controllers: list[str]) -> str:
    """The paper's layout: per task, interventions | execution time | smoothness per controller; paper in brackets."""
    by_key = {(r['task'], r['controller']): r for r in rows}
    tasks = list(dict.fromkeys(r['task'] for r in rows))
    header = ['Task', 'route (m)'] + [f'{what} {LABELS[c]}' for what in ('Int.', 'Time (s)', 'Jerk')
                                      for c in controllers]
    lines = []
    for task in tasks:
        line = [f'({task})', str(next(r['route_m'] for r in rows if r['task'] == task))]
        for metric, digits, paper_index in (('mean_interventions', 1, 0), ('mean_execution_time_s', 0, 1),
                                            ('mean_jerk', 3, 2)):
            for controller in controllers:
                r = by_key[(task, controller)]
                ours = cell(r[metric], digits) if r['available'] else 'n/a'
                if r['available'] and metric == 'mean_execution_time_s' and not all(
                        t['reached'] for t in r['trials_detail']):
                    ours += '†'
                paper = PAPER.get(task, {}).get(controller)
                line.append(f'{ours} [{paper[paper_index]}]' if paper else ours)
        lines.append(line)
    return ('### Table 1: learned vs classical controllers (ours [paper])\n\n' + markdown_table(header, lines)
            + '\nInterventions and jerk are means over trials; time is the mean over successful trials (over all '
              'when none succeeded); † marks a setting where a trial ran out of time before the goal. '
              'Paper numbers are from Stage with a Turtlebot; ours from MuJoCo with the simulated Spot, '
              'jerk in m/s³ of the commanded velocities.\n' + unavailable_notes(rows))
