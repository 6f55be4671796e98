"""boir's geometry against what ROS computed in the paper's experiment (needs ../shared).

One ``boir replay`` of trials 01–10 of every scenario, from the reconstructed poses on the rebuilt
map erl_test6 with the experiment's costmap settings, then:

- ``path_m`` within 2 % mean relative error of the recorded ``path`` values (ROS global_planner)
  and ``angle_deg`` within 0.5° mean absolute error of the recorded ``angle`` values, per
  scenario;
- BOIR's accuracy from the replayed observations within 3 points of BOIR's accuracy on the
  recorded observations, per scenario.
"""

from __future__ import annotations

import csv
import warnings
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from boir.cli.main import main
from boir.geometry.fields import FieldSolver
from boir.geometry.grid import ERL_COSTMAP
from boir.io.fieldcache import FieldCache
from boir.io.goals import read_goals
from boir.io.mapfile import read_map
from tests.builders import SHARED

ERL = SHARED / "erl"
MAP = SHARED / "maps" / "erl_test6.yaml"

pytestmark = [
    pytest.mark.shared,
    pytest.mark.slow,
    pytest.mark.skipif(
        not (MAP.exists() and (ERL / "trajectories").is_dir()),
        reason="../shared (map and ERL recordings) not present",
    ),
]


def _recorded(scenario: str, kind: str, stem: str, goal: int, trial: int) -> np.ndarray:
    path = ERL / "data_collection" / f"data{scenario}" / kind / f"{stem}{goal}_{trial:02d}.text"
    rows = [line.split(",") for line in path.read_text().splitlines() if line.strip()]
    return np.array([float(r[1]) for r in rows])


def _table1(folder: Path) -> dict[str, float]:
    with (folder / "table1.csv").open(newline="") as handle:
        return {r["scenario"]: float(r["accuracy_mean"]) for r in csv.DictReader(handle)}


@pytest.fixture(scope="module")
def field_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One field cache for the module: each goal's field is solved once (about 4 s each on the
    full map) and shared by the replay and the snapping test; fresh every run, so a change to
    the solver is always tested."""
    return tmp_path_factory.mktemp("fields")


@pytest.fixture(scope="module")
def replayed(tmp_path_factory: pytest.TempPathFactory, field_cache: Path) -> Path:
    out = tmp_path_factory.mktemp("replay") / "out"
    trajectories = sorted(str(p) for p in (ERL / "trajectories").glob("scenario*.csv"))
    code = main(
        [
            "replay",
            *trajectories,
            "--map",
            str(MAP),
            "--goals",
            str(ERL / "goals"),
            "--out",
            str(out),
            "--quiet",
            "--methods",
            "BOIR",
            "--cache-dir",
            str(field_cache),
            "--threads",
            "2",
        ]
    )
    assert code == 0
    return out


def test_path_and_angle_match_ros(replayed: Path) -> None:
    rel: dict[str, list[float]] = defaultdict(list)
    ang: dict[str, list[float]] = defaultdict(list)
    rows: dict[tuple[str, int, int], list[tuple[float, float]]] = defaultdict(list)
    with (replayed / "observations.csv").open(newline="") as handle:
        for r in csv.DictReader(handle):
            key = (r["scenario"], int(r["trial"]), int(r["goal"]))
            rows[key].append((float(r["path_m"]), float(r["angle_deg"])))
    assert {k[0] for k in rows} == {"1", "2", "3", "4"}
    for (scenario, trial, goal), values in rows.items():
        ours = np.array(values)
        path = _recorded(scenario, "path", "path", goal, trial)
        angle = _recorded(scenario, "angle", "angle", goal, trial)
        assert path.shape[0] == ours.shape[0]
        rel[scenario] += (np.abs(ours[:, 0] - path) / path).tolist()
        ang[scenario] += np.abs(ours[:, 1] - angle).tolist()
    report = {s: (100 * float(np.mean(rel[s])), float(np.mean(ang[s]))) for s in sorted(rel)}
    for mean_rel_pct, mean_ang in report.values():
        assert np.isfinite(mean_rel_pct), report
        assert mean_rel_pct < 2.0, report
        assert mean_ang < 0.5, report


def test_replayed_boir_accuracy_matches_recorded(replayed: Path, tmp_path: Path) -> None:
    recorded = tmp_path / "recorded"
    assert (
        main(
            [
                "reproduce",
                str(ERL / "data_collection"),
                "--out",
                str(recorded),
                "--quiet",
                "--methods",
                "BOIR",
            ]
        )
        == 0
    )
    ours, theirs = _table1(replayed), _table1(recorded)
    assert sorted(ours) == ["1", "2", "3", "4"]
    for scenario, value in theirs.items():
        assert abs(ours[scenario] - value) <= 3.0, (scenario, ours[scenario], value)


def test_goal_inside_the_inscribed_radius_is_snapped(replayed: Path, field_cache: Path) -> None:
    # Goal 3.b is 0.335 m from an obstacle, inside the 0.35 m inscribed radius; ROS planned to it.
    # After the replay its field is in the cache; the goal is still checked and snapped.
    solver = FieldSolver(read_map(MAP), ERL_COSTMAP, cache=FieldCache(field_cache))
    goal_b = read_goals(ERL / "goals" / "scenario3.yaml").goals[1]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        field = solver.solve(goal_b)
    assert any("'b'" in str(w.message) and "inflated zone" in str(w.message) for w in caught)
    assert 0 < field.snap_m < 0.05
