"""Episodes as jobs run in parallel worker processes (each keeps its last world, simulator and policy loaded)."""

from __future__ import annotations

import multiprocessing
import os
import traceback
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from intentionnet_eval.imitation.worlds import WorldSource


@dataclass(frozen=True)
class Job:
    """One episode to run: which world and route, who drives, where (if anywhere) to record."""

    index: int
    source: WorldSource
    route_kind: str               # train | eval: which routes section of the config draws the route
    seed: int                     # route, noise and appearance randomness
    config: dict[str, Any]
    driver: str = 'expert'
    dart_scale: float = 1.0
    expert_share: float = 0.0
    localisation: str = 'truth'
    out_dir: str | None = None
    policy_path: str | None = None
    baseline: tuple[str, str] | None = None   # (method, baselines YAML): a classical controller drives
    fixed_appearance: bool = False   # evaluation: one look per world, so every controller sees the same


_cache: dict[str, Any] = {}


def _world_bundle(job: Job):
    """The world, its route sampler and a simulator, reused while consecutive jobs share them."""
    from intentionnet_eval.imitation.episode import make_sim
    from intentionnet_eval.imitation.routes import RouteSampler
    from intentionnet_eval.imitation.worlds import load_world

    appearance = job.source.seed if job.fixed_appearance else job.seed * 100_003 + job.index
    if _cache.get('world_key') != job.source:
        world = load_world(job.source)
        routes = job.config['routes']
        clearance = routes['floorplan_min_clearance_m'] if job.source.map_yaml else routes['min_clearance_m']
        _cache.update(world_key=job.source, world=world, sampler=RouteSampler(world.planning_grid, clearance),
                      sim_key=None)
    if _cache.get('sim_key') != (job.source, appearance):
        if _cache.get('sim') is not None:
            _cache['sim'].close()
        _cache.update(sim=make_sim(_cache['world'], job.config['sim'], appearance), sim_key=(job.source, appearance))
    return _cache['world'], _cache['sampler'], _cache['sim']


def _policy(job: Job):
    """The job's controller: a classical baseline, or the policy of a checkpoint, loaded once per worker
    (reloaded when the file changes)."""
    if job.baseline is not None:
        if _cache.get('policy_key') != job.baseline:
            from intentionnet_eval.baselines.config import load_baseline_config
            from intentionnet_eval.suites.drivers import BaselineDriver

            method, config_path = job.baseline
            _cache.update(policy=BaselineDriver(method, load_baseline_config(config_path)), policy_key=job.baseline)
        return _cache['policy']
    path = job.policy_path
    if path is None:
        return None
    mirror_average = bool(job.config['episode']['mirror_average'])
    key = (path, os.stat(path).st_mtime_ns, mirror_average)
    if _cache.get('policy_key') != key:
        from intentionnet_controller import load_policy

        _cache.update(policy=load_policy(path, mirror_average=mirror_average), policy_key=key)
    return _cache['policy']


def route_settings(job: Job) -> dict[str, Any]:
    """Length and turn bounds for the job's route (floor plans get their own evaluation bounds)."""
    routes = job.config['routes']
    if job.route_kind == 'eval' and job.source.map_yaml is not None:
        return routes['eval_floorplan']
    return routes[job.route_kind]


class EpisodeError(RuntimeError):
    """An episode raised; the message names the job (world, index, seed) and the error."""


def run_job(job: Job) -> dict[str, Any]:
    """Run one episode; its JSON summary, or a failure record (`error`, `traceback`) when it raised.

    The record travels back from a worker like a summary, so one bad world or route need not lose the rest."""
    try:
        return _run_episode(job)
    except Exception as exc:  # any failure of one episode becomes its record
        return {'index': job.index, 'world': job.source.name, 'driver': job.driver, 'seed': job.seed,
                'error': f'{type(exc).__name__}: {exc}', 'traceback': traceback.format_exc()}


def failure_message(record: dict[str, Any]) -> str:
    """One line naming the failed episode."""
    return f'episode {record["index"]} on {record["world"]} (seed {record["seed"]}) failed: {record["error"]}'


def _run_episode(job: Job) -> dict[str, Any]:
    """Run one episode; returns its JSON summary (with the bag path when recorded)."""
    from intentionnet_common.intention_rule import encode_rule
    from intentionnet_controller.bags import INTENTION_RULE_KEY
    from intentionnet_eval.imitation.episode import Episode, EpisodeSettings, out_path
    from intentionnet_eval.imitation.recording import EpisodeRecorder
    from intentionnet_planner.intentions.tracker import IntentionTracker  # noqa: F401 - import order of the planner
    from intentionnet_planner.search.config import PlannerConfig

    world, sampler, sim = _world_bundle(job)
    rng = np.random.default_rng([job.seed, job.index])
    sim.reseed(job.seed, job.index)   # whichever runs this worker drove before
    bounds = route_settings(job)
    route = sampler.sample(rng, bounds['min_length_m'], bounds['max_length_m'], bounds['min_turns'])
    cfg = job.config
    settings = EpisodeSettings.from_config(cfg['episode'], cfg['expert'], cfg['dart'], cfg['scan_matching'],
                                           driver=job.driver,
                                           dart_scale=job.dart_scale, expert_share=job.expert_share,
                                           localisation=job.localisation)
    planner = PlannerConfig.from_mapping(cfg['planner'], 'planner')
    episode = Episode(world, sim, sampler, settings, planner, rng)
    recorder = None
    if job.out_dir is not None:
        recorder = EpisodeRecorder(out_path(Path(job.out_dir), job.index, world.name), settings.record_lpe,
                                   custom_data={INTENTION_RULE_KEY: encode_rule(planner.intention_rule())})
    try:
        result = episode.run(route, _policy(job), recorder)
    except BaseException:
        if recorder is not None:
            recorder.abort()
        raise
    if recorder is not None:
        result.bag = str(recorder.close())
    return {**result.summary(), 'index': job.index, 'driver': job.driver, 'seed': job.seed}


def _init_worker() -> None:
    """One torch thread per worker: the processes share the cores."""
    os.environ.setdefault('MUJOCO_GL', 'egl')
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass


def run_jobs(jobs: list[Job], workers: int, description: str, progress: bool = True,
             keep_going: bool = False) -> Iterator[dict[str, Any]]:
    """Yield episode summaries as they finish (in-process for one worker), with a progress bar.

    An episode that raises stops the run with EpisodeError, or with `keep_going` is yielded as its failure record
    (recording: the others are still worth having; evaluating: a missing episode would bias the table)."""
    from tqdm import tqdm

    bar = tqdm(total=len(jobs), desc=description, unit='episode', disable=not progress)
    failed = 0
    try:
        for summary in _summaries(jobs, workers):
            if 'error' in summary:
                if not keep_going:
                    raise EpisodeError(f'{description}: {failure_message(summary)}')
                failed += 1
            bar.update(1)
            bar.set_postfix(world=summary['world'][:18], ok=summary.get('success', False), failed=failed)
            yield summary
    finally:
        bar.close()


def _summaries(jobs: list[Job], workers: int) -> Iterator[dict[str, Any]]:
    """Run the jobs here (one worker) or in a pool of spawned processes, yielding results as they finish."""
    if workers <= 1 or len(jobs) <= 1:
        _init_worker()
        yield from map(run_job, _by_world(jobs))
        return
    context = multiprocessing.get_context('spawn')
    with context.Pool(min(workers, len(jobs)), initializer=_init_worker, maxtasksperchild=None) as pool:
        yield from pool.imap_unordered(run_job, _by_world(jobs), chunksize=1)


def split_failures(results: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """(episodes that ran, failure records) of a keep-going run."""
    return [r for r in results if 'error' not in r], [r for r in results if 'error' in r]


def _by_world(jobs: list[Job]) -> list[Job]:
    """Jobs of one world next to each other, so workers rebuild worlds rarely."""
    return sorted(jobs, key=lambda job: (job.source.name, job.index))


def with_output(jobs: list[Job], out_dir: Path) -> list[Job]:
    """The same jobs, recording into out_dir."""
    return [replace(job, out_dir=str(out_dir)) for job in jobs]
