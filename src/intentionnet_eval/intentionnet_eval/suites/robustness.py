"""Table 3: DECISION against DWA when the planner's map is wrong (no obstacles, scaled, a hand-drawn sketch).

The world is always the true office with its furniture. The planner plans on the map it is given; on a
metrically wrong map the robot localises by odometry from the start marked on that map, so its believed
pose drifts away from the map's features as it walks (the paper's combined planning and localisation error).
Interventions and success are judged in the true world, on the true route.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from intentionnet_eval.suites.common import (
    LABELS,
    SuiteContext,
    cell,
    markdown_table,
    row,
    run_rows,
    save_results,
    start_pose,
    truncate,
    unavailable_notes,
)

# Table 3 of the paper (real Spot, office): SR (%), Avg. Int., smoothness, Avg. Ex. Time (s); None: not run.
PAPER = {
    'original': {'dwa': (60, 0.6, 0.042, 60.9), 'dlm': (80, 0.2, 0.016, 36.3)},
    'no_obstacles': {'dwa': (60, 0.8, 0.045, 55.4), 'dlm': (80, 0.2, 0.014, 46.6)},
    'scaled_1.5': {'dwa': (0, 7, 0.017, 74.3), 'dlm': (100, 0, 0.018, 36.8)},
    'scaled_1.33': {'dwa': None, 'dlm': (60, 0.6, 0.019, 36.7)},
    'hand_drawn': {'dwa': (20, 4, 0.027, 78.0), 'dlm': (80, 0.2, 0.018, 36.0)},
}
TITLES = {'original': 'Original', 'no_obstacles': 'No obstacles', 'scaled_1.5': 'No obstacles + Scaled to 1.5 AR',
          'scaled_1.33': 'No obstacles + Scaled to 1.33 AR', 'hand_drawn': 'No obstacles + Hand-drawn'}


def run(ctx: SuiteContext) -> dict[str, Any]:
    """Every map variant, DWA and DECISION, N trials."""
    from intentionnet_common.geometry import Pose2D
    from intentionnet_eval.suites.closed_loop import (
        OdometryLocalisation,
        PlannerSide,
        ReferenceLeg,
        TruthLocalisation,
        run_trial,
    )
    from intentionnet_eval.suites.maps import office, office_variants
    from intentionnet_eval.suites.plots import Panel, trajectories, trial_bars
    from intentionnet_eval.suites.routes import plan_through, single_layer_route

    section = ctx.config['robustness']
    settings, planner_config = ctx.trial_settings(), ctx.planner_config()
    truth = office()
    variants = office_variants(truth)
    reference = truncate(plan_through(truth.grid, truth.waypoints, planner_config), ctx.max_route_m())
    goal = tuple(reference[-1])
    layer = truth.grid.map_id
    sim = ctx.sim(truth.world_grid, truth.scenario, ctx.seed)
    rows, truth_panels, map_panels = [], [], []
    for name in section['variants']:
        variant = variants[name]
        planned = plan_through(variant.grid, [variant.to_map(*truth.waypoints[0]), variant.to_map(*goal)],
                               planner_config)
        planner = PlannerSide(single_layer_route(layer, planned, planner_config), {layer: variant.grid},
                              planner_config)
        believed_start = start_pose(planned, np.random.default_rng(0), jitter=False)

        def trial(driver, index, planner=planner, variant=variant, believed_start=believed_start):
            start = start_pose(reference, np.random.default_rng([ctx.seed, index]), jitter=index > 0)
            if variant.exact:
                localisation = TruthLocalisation()
            else:
                # The operator marks the start on the wrong map; the heading is the robot's true one.
                localisation = OdometryLocalisation(layer, Pose2D(believed_start.x, believed_start.y, start.yaw), {})
            return run_trial(sim, planner, [ReferenceLeg(layer, reference)], start, driver, localisation, settings,
                             noise_seed=[ctx.seed, index])

        skipped = [c for c in section['controllers'] if name in section['skip'].get(c, [])]
        variant_rows, traces = run_rows(ctx, {'variant': name}, [c for c in section['controllers']
                                                                 if c not in skipped], trial, name)
        rows += variant_rows + [row({'variant': name}, c, None, f'{LABELS[c]} is not run on "{name}" (as in the '
                                    'paper, where it failed every trial of the milder scaling)') for c in skipped]
        truth_panels.append(Panel(f'{TITLES[name]}: true world', truth.grid, reference, traces))
        map_panels.append(Panel(f"{TITLES[name]}: planner's map, believed pose", variant.grid, planned, traces,
                                believed=True))
    sim.close()
    figures = {'trajectories': trajectories(truth_panels + map_panels, columns=max(1, len(truth_panels))),
               'interventions': trial_bars([TITLES[v] for v in section['variants']],
                                           {c: [[t.metrics.interventions for t in p.traces.get(c, [])]
                                                for p in truth_panels] for c in section['controllers']},
                                           'interventions per trial', 'Table 3: interventions per trial')}
    markdown = table(rows, section['controllers'])
    out = save_results(ctx, rows, markdown, figures, {'paper': PAPER})
    return {'rows': rows, 'markdown': markdown, 'out_dir': str(out)}


def table(rows: list[dict[str, Any]], controllers: list[str]) -> str:
    """The paper's layout: per map modification, SR | Avg. Int. | Smoothness | Avg. Ex. Time for DWA and DEC."""
    by_key = {(r['variant'], r['controller']): r for r in rows}
    variants = list(dict.fromkeys(r['variant'] for r in rows))
    names = {'dwa': 'DWA', 'dlm': 'DEC'}
    header = ['Map modifications'] + [f'{what} {names.get(c, c.upper())}' for what in
                                      ('SR (%)', 'Avg. Int.', 'Smoothness', 'Time (s)') for c in controllers]
    lines = []
    for variant in variants:
        line = [TITLES[variant]]
        for metric, digits, index, scale in (('success_rate', 0, 0, 100.0), ('mean_interventions', 1, 1, 1.0),
                                             ('mean_jerk', 3, 2, 1.0), ('mean_execution_time_s', 1, 3, 1.0)):
            for controller in controllers:
                r = by_key.get((variant, controller))
                ours = cell(r[metric] * scale, digits) if r and r['available'] else '-'
                paper = PAPER.get(variant, {}).get(controller)
                line.append(f'{ours} [{paper[index] if paper else "-"}]')
        lines.append(line)
    return ('### Table 3: robustness to wrong maps (ours [paper])\n\n' + markdown_table(header, lines)
            + '\nSR: trials reaching the goal with no intervention; time over successful trials; smoothness is '
              'mean jerk (m/s³) of the commands. Paper: real Spot in an office, N = 10 (5 for some rows).\n'
            + unavailable_notes(rows))
