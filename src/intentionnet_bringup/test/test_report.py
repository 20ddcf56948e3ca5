"""The run picture frames the outdoor part of a run instead of the whole campus."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

from intentionnet_bringup.report import _zoom_to_run, draw_report
from intentionnet_bringup.run_log import RunLog
from intentionnet_planner.maplite import load_site

matplotlib.use('Agg')
import matplotlib.pyplot as plt

SITE = Path(__file__).resolve().parents[3] / 'maps' / 'demo_campus'


def outdoor_log() -> RunLog:
    """A short walk south of the Library door, with its planned route."""
    log = RunLog()
    for k in range(20):
        log.add_truth(float(k), 'utm', 443921.0, 4656216.0 - k)
        log.estimate.append((float(k), 'utm', 443922.0, 4656216.0 - k))
    log.planned['utm'].append(np.array([[443921.0, 4656216.0], [443921.0, 4656187.0], [443976.0, 4656187.0]]))
    return log


def test_the_outdoor_panel_frames_the_route_and_the_tracks():
    fig, ax = plt.subplots()
    _zoom_to_run(ax, outdoor_log(), 'utm', margin_m=10.0)
    assert ax.get_xlim() == (443911.0, 443986.0) and ax.get_ylim() == (4656177.0, 4656226.0)
    plt.close(fig)


def test_the_report_is_drawn(tmp_path):
    draw_report(load_site(SITE), outdoor_log(), tmp_path / 'report.png', 'outdoors')
    assert (tmp_path / 'report.png').stat().st_size > 10_000
