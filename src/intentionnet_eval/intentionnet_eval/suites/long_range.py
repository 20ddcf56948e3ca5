"""Section 7: routes of hundreds of metres across floors, buildings and outdoors, localised on odometry alone."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from intentionnet_common.geometry import Pose2D
from intentionnet_eval.suites.common import (
    LABELS,
    SuiteContext,
    cell,
    markdown_table,
    run_rows,
    save_results,
    start_pose,
    truncate,
    unavailable_notes,
)

# Section 7 (real Spot, NUS campus): interventions per run and the estimated final odometry drift.
PAPER = {'route_1': {'length_m': 1000, 'interventions': [4, 3], 'drift_m': 15.0},
         'route_2': {'length_m': 550, 'interventions': [6, 6], 'drift_m': None}}


def run(ctx: SuiteContext) -> dict[str, Any]:
    """Every configured route, every controller, N trials."""
    from intentionnet_bridge.sim import SimWorld, SpotSim
    from intentionnet_eval.suites.closed_loop import OdometryLocalisation, PlannerSide, ReferenceLeg, run_trial
    from intentionnet_eval.suites.plots import trial_bars
    from intentionnet_planner.maplite import load_site
    from intentionnet_planner.maplite.site import parse_place
    from intentionnet_planner.search.route_planner import plan_route

    section = ctx.config['long_range']
    settings, planner_config = ctx.trial_settings(), ctx.planner_config()
    settings = replace(settings, off_route_m=section['off_route_m'])   # the paper: "deviates significantly"
    rows, figures, drifts = [], {}, {}
    for spec in section['routes']:
        site_dir = outdoor_site(ctx, spec['osm']) if 'osm' in spec else ctx.root / section['site']
        site = load_site(site_dir)
        sim = SpotSim(SimWorld.from_site(site, seed=ctx.seed),
                      {**ctx.config['sim'], 'seed': ctx.seed, 'odometry': dict(section['odometry'])})
        exits = exit_positions(site)
        grids = {map_id: local.grid for map_id, local in site.local_maps.items()}
        route = plan_route(site, parse_place(site, spec['start']), parse_place(site, spec['goal']), planner_config)
        reference = truncated_legs([ReferenceLeg(leg.layer, leg.path) for leg in route.legs], ctx.max_route_m())
        planner = PlannerSide(route, grids, planner_config)
        first = reference[0]

        def trial(driver, index, reference=reference, planner=planner, first=first, sim=sim, exits=exits):
            start = start_pose(first.polyline, np.random.default_rng([ctx.seed, index]), jitter=False)
            # A start place snapped beside a wall, facing a path that bends off it, is set down clear of the wall.
            start = sim.free_pose_near(first.layer, start.x, start.y, start.yaw)
            localisation = OdometryLocalisation(first.layer, start, exits, same_frames=True)
            return run_trial(sim, planner, reference, start, driver, localisation, settings,
                             noise_seed=[ctx.seed, index])

        length = sum(float(np.linalg.norm(np.diff(leg.polyline, axis=0), axis=1).sum()) for leg in reference)
        group = {'route': spec['name'], 'site': site.name, 'route_m': round(length, 1),
                 'layers': [leg.layer for leg in reference]}
        route_rows, traces = run_rows(ctx, group, section['controllers'], trial, spec['name'])
        for r in route_rows:
            if r['available']:
                r['mean_final_drift_m'] = float(np.mean([t['final_drift_m'] for t in r['trials_detail']]))
                r['max_drift_m'] = float(max(t['max_drift_m'] for t in r['trials_detail']))
        rows += route_rows
        figures[f'{spec["name"]}_trajectories'] = route_figure(site, sim, spec['name'], reference, traces)
        drifts[spec['name']] = traces
        sim.close()
    names = [s['name'] for s in section['routes']]
    figures['interventions'] = trial_bars(names, {c: [[t.metrics.interventions for t in drifts[n].get(c, [])]
                                                      for n in names] for c in section['controllers']},
                                          'interventions per run', 'Long-range: interventions per run')
    markdown = table(rows)
    out = save_results(ctx, rows, markdown, figures, {'paper': PAPER})
    return {'rows': rows, 'markdown': markdown, 'out_dir': str(out)}


def outdoor_site(ctx: SuiteContext, osm: str):
    """A GPS-only site on an OSM file (e.g. the real Northwestern extract), written under runs/ (never copied)."""
    import yaml

    path = Path(osm) if Path(osm).is_absolute() else (ctx.root / osm).resolve()
    if not path.is_file():
        raise ValueError(f'long_range route osm file {path} not found')
    site_dir = ctx.root / 'runs' / 'eval' / 'sites' / path.name.split('.')[0]
    site_dir.mkdir(parents=True, exist_ok=True)
    manifest = {'name': f'{path.name.split(".")[0]}_outdoors', 'description': f'outdoor walking graph of {path.name}',
                'gps_layer': {'osm': str(path)}, 'local_maps': [], 'exits': [], 'connections': []}
    target = site_dir / 'site.yaml'
    text = yaml.safe_dump(manifest, sort_keys=False)
    if not target.exists() or target.read_text() != text:
        staging = site_dir / '.site.yaml.tmp'
        staging.write_text(text)
        staging.replace(target)
    return site_dir


def exit_positions(site) -> dict[tuple[str, str], tuple[float, float]]:
    """Where each Exit lies in each layer it joins: its floor plan, and UTM for outdoors doors of placed maps."""
    positions = {}
    for exit_id, exit_ in site.exits.items():
        positions[(exit_id, exit_.map)] = tuple(exit_.position)
        placement = site.map_to_utm(exit_.map) if exit_.type == 'outdoors' else None
        if placement is not None:
            utm = placement.compose(Pose2D(exit_.position[0], exit_.position[1], 0.0))
            positions[(exit_id, 'utm')] = (utm.x, utm.y)
    return positions


def truncated_legs(legs: list, max_m: float | None) -> list:
    """The first `max_m` metres of a multi-layer reference (all of it when None)."""
    if max_m is None:
        return legs
    kept, left = [], max_m
    for leg in legs:
        length = float(np.linalg.norm(np.diff(leg.polyline, axis=0), axis=1).sum())
        kept.append(type(leg)(leg.layer, truncate(leg.polyline, left)))
        left -= length
        if left <= 0:
            break
    return kept


def route_figure(site, sim, name: str, reference: list, traces: dict[str, list]):
    """The whole route in the world frame: every layer's reference, every run's true track, interventions."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from intentionnet_eval.suites.plots import COLOURS, _split_jumps

    figure, axis = plt.subplots(figsize=(9, 6))
    for leg in reference:
        layer = sim.world.layers[leg.layer]
        world = np.array([[p.x, p.y] for p in (layer.to_world_pose(Pose2D(x, y, 0.0)) for x, y in leg.polyline)])
        axis.plot(*world.T, 'k--', lw=1.0)
        axis.annotate(leg.layer, world[len(world) // 2], fontsize=7)
    for controller, results in traces.items():
        for index, result in enumerate(results):
            axis.plot(*_split_jumps(result.world_xy, 3.0).T, color=COLOURS.get(controller, 'k'), lw=0.9,
                      label=f'{controller.upper()} (drift {cell(result.metrics.final_drift_m, 1)} m)'
                      if index == 0 else None)
    axis.set_aspect('equal')
    axis.set_title(f'{name} on {site.name}: reference (dashed) and true tracks')
    axis.legend(fontsize=8)
    figure.tight_layout()
    return figure


def table(rows: list[dict[str, Any]]) -> str:
    """Per route and controller: length, interventions per run and per 100 m, final drift; the paper's beside."""
    header = ['Route', 'Controller', 'length (m)', 'layers', 'Int. per run', 'Int. per 100 m', 'final drift (m)',
              'max drift (m)', 'paper: Int. per run', 'paper: drift (m)']
    lines = []
    for r in rows:
        paper = PAPER.get(r['route'], {})
        ours = (cell(r['mean_interventions'], 1), cell(r['interventions_per_100m'], 2),
                cell(r['mean_final_drift_m'], 1), cell(r['max_drift_m'], 1)) if r['available'] else ('n/a',) * 4
        lines.append([r['route'], LABELS[r['controller']], str(r['route_m']), ' > '.join(dict.fromkeys(r['layers'])),
                      *ours, ', '.join(map(str, paper.get('interventions', []))) or '-',
                      cell(paper.get('drift_m'), 0)])
    return ('### Long-range navigation (section 7), odometry only (ours; paper: real Spot, NUS campus)\n\n'
            + markdown_table(header, lines)
            + '\nDrift: believed vs true position; the localiser re-anchors at every Exit it passes (stairs, '
              'linkways, doors), so the final drift is what built up since the last one.\n' + unavailable_notes(rows))
