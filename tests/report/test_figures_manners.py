"""The report's figures leave the caller's matplotlib alone and stay light in vector output."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from boir.geometry.grid import OccupancyGrid
from boir.report.figures import belief_figure, map_figure
from boir.trial import Goal, Observations, Trace, Trial

SCRIPT = """
import sys, tempfile, pathlib
import matplotlib
matplotlib.use("svg")
import numpy as np
from boir.geometry.grid import OccupancyGrid
from boir.report.figures import belief_figure, map_figure
from boir.trial import Goal, Observations, Trace, Trial
grid = OccupancyGrid(np.zeros((20, 30), dtype=np.int8), resolution_m=0.1)
goals = (Goal("a", 0.5, 1.5), Goal("b", 2.5, 1.5))
obs = Observations(angle_deg=[[10.0, 40.0]] * 3, path_m=[[3.0, 4.0]] * 3,
                   euclid_m=[[3.0, 4.0]] * 3)
trial = Trial("1", 1, ("a", "b"), np.arange(3.0), obs, truth_sequence=(0,),
              poses=[[1.0, 0.5, 1.5], [1.0, 1.0, 1.5], [1.0, 1.5, 1.5]])
trace = Trace("BOIR", np.log([[0.6, 0.4]] * 3))
out = pathlib.Path(tempfile.mkdtemp())
map_figure(out / "m.png", grid, goals, [trial], {("1", 1, "BOIR"): trace})
belief_figure(out / "b.png", trial, {"BOIR": trace})
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules)
"""


def test_figures_do_not_switch_the_callers_backend_or_load_pyplot() -> None:
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True, timeout=120
    )
    assert done.stdout.split() == ["svg", "False"]


def _trial(steps: int) -> tuple[OccupancyGrid, tuple[Goal, Goal], Trial, Trace]:
    grid = OccupancyGrid(np.zeros((40, 60), dtype=np.int8), resolution_m=0.1)
    goals = (Goal("a", 1.0, 3.0), Goal("b", 5.0, 3.0))
    t = np.arange(float(steps))
    obs = Observations(
        angle_deg=np.tile([10.0, 40.0], (steps, 1)),
        path_m=np.tile([3.0, 4.0], (steps, 1)),
        euclid_m=np.tile([3.0, 4.0], (steps, 1)),
    )
    poses = np.column_stack(
        [1.0 + 4.0 * t / steps, 0.5 + 2.0 * np.sin(t / 9.0) ** 2, np.zeros(steps)]
    )
    trial = Trial("1", 1, ("a", "b"), t, obs, truth_sequence=(0,), poses=poses)
    belief = np.tile([0.6, 0.4], (steps, 1))
    return grid, goals, trial, Trace("BOIR", np.log(belief))


def test_trajectories_are_rasterised_in_vector_output(tmp_path: Path) -> None:
    grid, goals, trial, trace = _trial(2000)
    path = map_figure(tmp_path / "map.svg", grid, goals, [trial], {("1", 1, "BOIR"): trace})
    text = path.read_text()
    # 2000 segments as vector paths would be thousands of <path> elements; rasterised they are
    # an embedded image next to the map's.
    assert text.count("<path") < 200
    assert text.count("<image") >= 2


def test_one_figure_object_is_reused(tmp_path: Path) -> None:
    from boir.report.plots import figure

    grid, goals, trial, trace = _trial(50)
    canvas = figure(7.5, 4.0, 100)
    map_figure(tmp_path / "a.png", grid, goals, [trial], {("1", 1, "BOIR"): trace}, reuse=canvas)
    belief_figure(tmp_path / "b.png", trial, {"BOIR": trace}, reuse=canvas)
    assert len(canvas.axes) == 1  # cleared between plots: only the belief panel is left
    assert (tmp_path / "a.png").stat().st_size > 1000
    assert (tmp_path / "b.png").stat().st_size > 1000


def test_a_reused_figure_draws_as_a_new_one(tmp_path: Path) -> None:
    # A chart on axes that showed another chart before looks as on new axes: a log-loss chart
    # after an accuracy chart keeps no limits of it, an earliness chart no log-loss grid.
    from PIL import Image

    from boir.report.plots import figure, metric_charts
    from boir.scoring.stats import Table1Row

    rows = [
        Table1Row(s, m, 10, acc, 5.0, ll, 0.1, earliness_mean=e, earliness_sd=0.1)
        for s, m, acc, ll, e in (
            ("1", "BOIR", 90.0, 0.2, 0.1),
            ("1", "ECF", 70.0, 0.9, 0.4),
            ("2", "BOIR", 85.0, 0.4, 0.2),
            ("2", "ECF", 60.0, 1.5, 0.6),
        )
    ]
    (tmp_path / "seq").mkdir()
    (tmp_path / "new").mkdir()
    canvas = figure(7.5, 4.0, 100)
    all_three = ("accuracy", "logloss", "earliness")
    metric_charts(rows, tmp_path / "seq", metrics=all_three, reuse=canvas)
    for metric in ("logloss", "earliness"):
        metric_charts(rows, tmp_path / "new", metrics=(metric,), reuse=figure(7.5, 4.0, 100))
        with (
            Image.open(tmp_path / "seq" / f"{metric}.png") as a,
            Image.open(tmp_path / "new" / f"{metric}.png") as b,
        ):
            assert a.tobytes() == b.tobytes(), metric
