"""``boir replay`` and the pose-table reader: small maps made here, and the shared experiment."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from boir.cli.main import main
from boir.cli.replay import goal_files
from boir.errors import GoalError, TrajectoryError
from boir.geometry.grid import OccupancyGrid
from boir.io.goals import GoalSet, write_goals
from boir.io.mapfile import write_map
from boir.io.trajectories import read_trajectory_csv
from boir.trial import Goal

HEADER = "scenario,trial,step,t,x,y,yaw\n"


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("scenario,trial,step,t,x,y\n1,1,0,0,0,0\n", "missing column 'yaw'"),
        (HEADER + "1,1,0,0.0,abc,0,0\n", r"line 2, column x: expected a number, got 'abc'"),
        (HEADER + "1,1,0,0.0,0,nan,0\n", "line 2, column y: 'nan' is not a finite number"),
        (HEADER + "1,1,0,0.0,0,0,inf\n", "column yaw"),
        (HEADER + "1,1,1,0.0,0,0,0\n", r"steps must run 0, 1, 2"),
        (HEADER + "1,1,0,1.0,0,0,0\n1,1,1,0.5,0,0,0\n", r"time goes backwards at step 1"),
        (HEADER + "x,1,0,1.0,0,0,0\n", "must be integers"),
        (HEADER, "no rows"),
    ],
)
def test_pose_table_errors(tmp_path: Path, body: str, message: str) -> None:
    path = _write(tmp_path / "poses.csv", body)
    with pytest.raises(TrajectoryError, match=message):
        read_trajectory_csv(path)


def test_pose_table_missing_file(tmp_path: Path) -> None:
    with pytest.raises(TrajectoryError, match="file not found"):
        read_trajectory_csv(tmp_path / "none.csv")


def test_pose_table_groups_trials(tmp_path: Path) -> None:
    path = _write(
        tmp_path / "p.csv", HEADER + "2,1,0,0,1,2,0.5\n2,1,1,0.6,1,2,0.5\n2,3,0,0,5,5,0\n"
    )
    tables = read_trajectory_csv(path)
    assert [(t.scenario, t.trial, len(t.time_s)) for t in tables] == [("2", 1, 2), ("2", 3, 1)]
    assert tables[0].poses.tolist() == [[1.0, 2.0, 0.5], [1.0, 2.0, 0.5]]


def test_goal_files(tmp_path: Path) -> None:
    (tmp_path / "scenario2.yaml").write_text("")
    assert goal_files([str(tmp_path)], ["2"]) == {"2": tmp_path / "scenario2.yaml"}
    assert goal_files(["1=a.yaml", "2=b.yaml"], ["1", "2"]) == {
        "1": Path("a.yaml"),
        "2": Path("b.yaml"),
    }
    assert goal_files(["all.yaml"], ["1", "3"]) == {"1": Path("all.yaml"), "3": Path("all.yaml")}
    with pytest.raises(GoalError, match="no goal file for scenario 3"):
        goal_files(["1=a.yaml"], ["1", "3"])


@pytest.fixture
def open_arena(tmp_path: Path) -> dict[str, Path]:
    """An open 20 x 10 m room with two goals and a straight drive towards goal b."""
    occ = np.zeros((50, 100), dtype=np.int8)
    occ[0, :] = occ[-1, :] = 100
    occ[:, 0] = occ[:, -1] = 100
    grid = OccupancyGrid(occ, resolution_m=0.2)
    map_yaml = write_map(grid, tmp_path / "room.yaml")
    goals = write_goals(
        GoalSet((Goal("a", 3.0, 5.0), Goal("b", 17.0, 5.0))), tmp_path / "goals.yaml"
    )
    rows = [f"5,1,{k},{0.5 * k},{10.0 + 0.5 * k},5.0,0.0\n" for k in range(10)]
    traj = _write(tmp_path / "poses.csv", HEADER + "".join(rows))
    truth = _write(tmp_path / "truth.csv", "scenario,trial,goals\n5,1,2\n")
    return {"map": map_yaml, "goals": goals, "traj": traj, "truth": truth, "root": tmp_path}


def _replay(arena: dict[str, Path], *extra: str, recordings: Path | None = None) -> int:
    """``boir replay`` on the open room's files, into ``out/`` beside them; the truth from the
    room's truth table, or from ``recordings`` where given."""
    truth = ["--truth", str(arena["truth"])]
    if recordings is not None:
        truth = ["--recordings", str(recordings)]
    return main(
        [
            "replay",
            str(arena["traj"]),
            "--map",
            str(arena["map"]),
            "--goals",
            str(arena["goals"]),
            *truth,
            "--out",
            str(arena["root"] / "out"),
            *extra,
        ]
    )


def test_replay_on_an_open_room(open_arena: dict[str, Path]) -> None:
    out = open_arena["root"] / "out"
    code = _replay(open_arena, "--costmap", "ros", "--quiet")
    assert code == 0
    with (out / "observations.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["scenario", "trial", "step", "goal", "angle_deg", "path_m", "euclid_m"]
    assert len(rows) == 20
    first_a, first_b = rows[0], rows[1]
    # robot at (10, 5) heading +x: goal a is behind (180 deg, 7 m), goal b ahead (0 deg, 7 m)
    assert float(first_a["angle_deg"]) == pytest.approx(180.0)
    assert float(first_b["angle_deg"]) == pytest.approx(0.0, abs=1e-9)
    assert float(first_a["euclid_m"]) == pytest.approx(7.0)
    # in an open room the planner's path is the straight line, within the grid's resolution
    assert float(first_b["path_m"]) == pytest.approx(7.0, abs=0.3)
    with (out / "per_trial.csv").open(newline="") as handle:
        scores = {r["method"]: r for r in csv.DictReader(handle)}
    assert float(scores["BOIR"]["accuracy"]) == 100.0
    assert "BOIR-AIRM" not in scores  # no clicks
    assert (out / "table1.csv").exists()


def test_replay_in_two_threads_writes_the_same_files(
    open_arena: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    one, two = open_arena["root"] / "one", open_arena["root"] / "two"
    assert _replay(open_arena, "--quiet", "--out", str(one)) == 0
    assert _replay(open_arena, "--quiet", "--out", str(two), "--threads", "2") == 0
    names = sorted(p.name for p in one.iterdir())
    assert names == sorted(p.name for p in two.iterdir())
    assert "observations.csv" in names
    for name in names:
        if name == "boir-run.json":
            continue  # the run record holds the command line and the time: it differs
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
    assert _replay(open_arena, "--out", str(open_arena["root"] / "bad"), "--threads", "0") == 1
    assert "--threads: expected an integer >= 1, got 0" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("goals", "message"),
    [
        ("2>1", "--recordings"),  # a goal change needs the events of the recordings
        ("3", "names goal 3"),  # the room has two goals
    ],
)
def test_replay_refuses_a_truth_it_cannot_place(
    open_arena: dict[str, Path], capsys: pytest.CaptureFixture[str], goals: str, message: str
) -> None:
    _write(open_arena["truth"], f"scenario,trial,goals\n5,1,{goals}\n")
    code = _replay(open_arena)
    assert code == 1
    assert message in capsys.readouterr().err


def test_replay_goal_off_the_map(
    open_arena: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    write_goals(GoalSet((Goal("a", 3.0, 5.0), Goal("b", 70.0, 5.0))), open_arena["goals"])
    code = _replay(open_arena)
    err = capsys.readouterr().err
    assert code == 1
    assert err.count("\n") == 1
    assert "'b'" in err


def test_replay_pose_off_the_map(
    open_arena: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    rows = [f"5,1,{k},{0.5 * k},{10.0 + 0.5 * k},5.0,0.0\n" for k in range(4)]
    rows.append("5,1,4,2.0,1000.0,5.0,0.0\n")
    _write(open_arena["traj"], HEADER + "".join(rows))
    code = _replay(open_arena)
    err = capsys.readouterr().err
    assert code == 1
    assert "poses.csv: scenario 5 trial 1 step 4: pose (1000.0, 5.0) is outside the map" in err
    assert not (open_arena["root"] / "out").exists()


def test_replay_goal_file_must_match_the_recordings(
    open_arena: dict[str, Path],
    recordings: Callable[..., Path],
    capsys: pytest.CaptureFixture[str],
) -> None:
    root = recordings(n_trials=1, n_steps=12)  # scenario 1 was recorded with 3 goals
    rows = [f"1,1,{k},{0.5 * k},{5.0 + 0.5 * k},5.0,0.0\n" for k in range(12)]
    _write(open_arena["traj"], HEADER + "".join(rows))
    code = _replay(open_arena, recordings=root)
    err = capsys.readouterr().err
    assert code == 1
    assert "has 2 goals, but scenario 1 trial 1" in err
    assert "was recorded with 3" in err
