"""boir's geometry against what ROS computed in the paper's experiment (needs ../shared).

From the reconstructed poses of trials 01–10 of every scenario, on the rebuilt map erl_test6 with
the experiment's costmap settings, boir's ``path_m`` must be within 2 % mean relative error of
the recorded ``path`` values (ROS global_planner) and ``angle_deg`` within 0.5° mean absolute
error of the recorded ``angle`` values (issue 3 acceptance).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from boir.fields import FieldSolver, GoalFields
from boir.grid import ERL_COSTMAP
from boir.io.goals import read_goals
from boir.io.mapfile import read_map
from boir.observe import Observer

SHARED = Path(__file__).resolve().parents[2] / "shared"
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


def _recorded(scenario: int, kind: str, stem: str, goal: int, trial: int) -> np.ndarray:
    path = ERL / "data_collection" / f"data{scenario}" / kind / f"{stem}{goal}_{trial:02d}.text"
    rows = [line.split(",") for line in path.read_text().splitlines() if line.strip()]
    return np.array([float(r[1]) for r in rows])


@pytest.fixture(scope="module")
def solver() -> FieldSolver:
    return FieldSolver(read_map(MAP), ERL_COSTMAP)


def test_path_and_angle_match_ros(solver: FieldSolver) -> None:
    report = []
    for scenario in (1, 2, 3, 4):
        goals = read_goals(ERL / "goals" / f"scenario{scenario}.yaml")
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            fields = GoalFields(solver.solve_all(goals.goals, workers=2))
        if scenario == 3:
            # goal 3.b is 0.335 m from an obstacle, inside the inscribed radius: snapped
            assert any("'b'" in str(w.message) for w in caught)
            assert 0 < fields.snaps_m[1] < 0.05
        observer = Observer(goals.goals, fields)
        table = np.loadtxt(
            ERL / "trajectories" / f"scenario{scenario}.csv", delimiter=",", skiprows=1
        )
        rel: list[np.ndarray] = []
        ang: list[np.ndarray] = []
        for trial in range(1, 11):
            poses = table[table[:, 1] == trial][:, 4:7]
            obs = observer.trajectory(poses)
            for k in range(len(goals)):
                path = _recorded(scenario, "path", "path", k + 1, trial)
                angle = _recorded(scenario, "angle", "angle", k + 1, trial)
                assert path.shape[0] == obs.n_steps
                rel.append(np.abs(obs.path_m[:, k] - path) / path)
                ang.append(np.abs(obs.angle_deg[:, k] - angle))
        mean_rel = float(np.mean(np.concatenate(rel)))
        mean_ang = float(np.mean(np.concatenate(ang)))
        report.append(f"S{scenario}: path {100 * mean_rel:.2f}% angle {mean_ang:.3f}°")
        assert np.isfinite(mean_rel), report
        assert mean_rel < 0.02, report
        assert mean_ang < 0.5, report
    print("; ".join(report))
