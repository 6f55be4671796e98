"""``boir simulate``, ``boir evaluate`` and ``boir demo`` end to end, and their one-line errors."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from boir.cli.main import main
from boir.cli.simulate import arena_seed, simulate_arenas
from boir.errors import ParameterError
from boir.geometry.fields import GoalFields
from boir.geometry.grid import ERL_COSTMAP, OccupancyGrid
from boir.io.goals import GoalSet, write_goals
from boir.io.mapfile import write_map
from boir.io.trials import load_trials
from boir.sim.arenas import builtin_arena
from boir.trial import Goal
from tests.builders import one_line_error

CSV_FILES = ("per_trial.csv", "table1.csv", "table2.csv", "effect_sizes.csv")


def _quietly(argv: list[str], out: Path) -> None:
    """Run ``argv`` into ``out`` without progress output; it must succeed."""
    assert main([*argv, "--out", str(out), "--quiet"]) == 0


def _on_a_map(map_path: Path, goals: Path, start: str | Path, *extra: str) -> list[str]:
    """``boir simulate`` on a user's map, goal file and start (a pose or a start file)."""
    return [
        "simulate",
        "--map",
        str(map_path),
        "--goals",
        str(goals),
        "--start",
        str(start),
        *extra,
    ]


def test_simulate_then_evaluate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "sim"
    _quietly(["simulate", "--scenario", "S1", "3", "--trials", "2", "--seed", "4"], out)
    trial_set = load_trials(out)
    assert [(t.scenario, t.trial) for t in trial_set.trials] == [
        ("1", 1),
        ("1", 2),
        ("3", 1),
        ("3", 2),
    ]
    assert trial_set.map_grid("3") is not None
    assert (out / "maps" / "scenario3_goals.yaml").exists()
    # The same seed gives the same files; scenario 3 alone gives the same trials.
    again = tmp_path / "again"
    _quietly(["simulate", "--scenario", "3", "--trials", "2", "--seed", "4"], again)
    alone = load_trials(again).trials
    first, second = alone[1].poses, trial_set.trials[3].poses
    assert first is not None
    assert second is not None
    assert np.array_equal(first, second)

    report = tmp_path / "report"
    assert main(["evaluate", str(out), "--out", str(report), "--report"]) == 0
    printed = capsys.readouterr().out
    assert "Table I" in printed
    assert "Table II" in printed
    assert "BOIR-AIRM" in printed
    for name in (*CSV_FILES, "index.html", "map_3.png", "belief_1.png", "accuracy.png"):
        assert (report / name).exists(), name
    with (report / "table1.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert {r["scenario"] for r in rows} == {"1", "3"}


def test_simulate_on_a_users_map(tmp_path: Path) -> None:
    occ = np.zeros((60, 80), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[20:40, 35:45] = 100
    map_path = write_map(OccupancyGrid(occ, resolution_m=0.1), tmp_path / "mine.yaml")
    goals = write_goals(
        GoalSet((Goal("door", 1.0, 1.0), Goal("desk", 7.0, 5.0), Goal("shelf", 7.0, 1.0))),
        tmp_path / "goals.yaml",
    )
    out = tmp_path / "out"
    sequence = ("--sequence", "desk,door", "--clicks", "--trials", "2")
    _quietly(_on_a_map(map_path, goals, "1.0,4.5,0.0", *sequence), out)
    trials = load_trials(out).trials
    assert all(t.scenario == "custom" and t.truth_sequence == (1, 0) for t in trials)
    assert all(t.clicks for t in trials)
    # The exported start file runs the same setup again.
    again = tmp_path / "again"
    maps = out / "maps"
    rerun = _on_a_map(maps / "scenariocustom.yaml", goals, maps / "scenariocustom_start.yaml")
    _quietly([*rerun, "--trials", "1"], again)
    assert load_trials(again).trials[0].truth_sequence == (1, 0)


def _user_map(tmp_path: Path) -> tuple[Path, Path]:
    occ = np.zeros((40, 40), dtype=np.int8)
    occ[10:30, 10:30] = 100
    map_path = write_map(OccupancyGrid(occ, resolution_m=0.1), tmp_path / "m.yaml")
    goals = write_goals(GoalSet((Goal("a", 0.5, 0.5), Goal("b", 12.0, 3.0))), tmp_path / "g.yaml")
    return map_path, goals


def test_bad_input_gives_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = str(tmp_path / "x")
    one_line_error(capsys, ["simulate", "--scenario", "9", "--out", out], "unknown scenario")
    one_line_error(capsys, ["simulate", "--trials", "0", "--out", out], "at least 1 trial")
    one_line_error(capsys, ["demo", "--trials", "0", "--out", out], "at least 1 trial")
    map_path, goals = _user_map(tmp_path)
    ok_goals = write_goals(
        GoalSet((Goal("a", 0.5, 0.5), Goal("b", 3.5, 0.5))), tmp_path / "ok.yaml"
    )
    for goal_file, start, pattern in (
        (goals, "0.5,3.5,0", "goal 'b' at (12.0, 3.0) is off the map"),
        (ok_goals, "2.0,2.0,0", "lies in an obstacle"),
        (ok_goals, "two,2,0", "expected X,Y,YAW"),
    ):
        one_line_error(capsys, [*_on_a_map(map_path, goal_file, start), "--out", out], pattern)
    one_line_error(capsys, ["simulate", "--map", str(map_path), "--out", out], "go together")
    one_line_error(capsys, ["evaluate", str(tmp_path / "none"), "--out", out], "not a trial folder")
    assert not Path(out).exists()


@pytest.mark.parametrize("seed", ["-1", "-123456789"])
def test_negative_seed_is_a_one_line_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], seed: str
) -> None:
    out = str(tmp_path / "x")
    one_line_error(
        capsys, ["simulate", "--seed", seed, "--trials", "1", "--out", out], f"seed {seed}"
    )
    one_line_error(capsys, ["demo", "--seed", seed, "--out", out], f"seed {seed}")
    assert not Path(out).exists()


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_seed_is_checked_where_the_generator_is_built(seed: object) -> None:
    arena = builtin_arena("1")
    with pytest.raises(ParameterError, match="seed"):
        arena_seed(seed, arena)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="seed"):
        simulate_arenas([arena], 1, seed)  # type: ignore[arg-type]


def test_simulate_through_a_narrow_passage(tmp_path: Path) -> None:
    """A 4 × 3 m map at 0.1 m cells, a wall leaving a 0.9 m gap: the goal beyond it is reached."""
    occ = np.zeros((30, 40), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[:20, 20:22] = 100  # gap y 2.0 .. 2.9
    grid = OccupancyGrid(occ, resolution_m=0.1)
    map_path = write_map(grid, tmp_path / "small.yaml")
    goals = (Goal("a", 0.8, 0.8), Goal("b", 3.0, 1.5))
    goals_path = write_goals(GoalSet(goals), tmp_path / "g.yaml")
    assert GoalFields.build(grid, goals, ERL_COSTMAP).path_m(1.0, 2.0)[1] < 4.0
    out = tmp_path / "x"
    argv = [
        "simulate",
        "--map",
        str(map_path),
        "--goals",
        str(goals_path),
        "--start",
        "1.0,2.0,0",
        "--sequence",
        "a,b",
        "--trials",
        "5",
        "--out",
        str(out),
        "--quiet",
    ]
    assert main(argv) == 0
    trials = load_trials(out).trials
    assert len(trials) == 5
    for trial in trials:
        assert trial.poses is not None
        assert math.hypot(trial.poses[-1, 0] - 3.0, trial.poses[-1, 1] - 1.5) <= 0.6
