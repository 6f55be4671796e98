"""The built-in scenarios: valid maps whose geometry makes the paper's points."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from boir.errors import GoalError, ParameterError
from boir.geometry.fields import GoalFields
from boir.geometry.grid import ERL_COSTMAP, CostmapParams, OccupancyGrid
from boir.io.goals import read_goals
from boir.io.mapfile import read_map
from boir.sim.arenas import (
    ARENA_NAMES,
    Arena,
    IntentScript,
    StartPose,
    arena_from_files,
    builtin_arena,
    builtin_arenas,
    check_start,
    export_arena,
    normalize_arena_name,
    read_start,
)
from boir.trial import Goal


def _start_lengths(arena: Arena) -> tuple[list[float], list[float]]:
    fields = GoalFields.build(arena.grid, arena.goals, arena.costmap)
    s = arena.start
    path = fields.path_m(s.x_m, s.y_m)
    euclid = [math.hypot(g.x - s.x_m, g.y - s.y_m) for g in arena.goals]
    return path, euclid


def test_builtin_arenas_are_small_and_valid() -> None:
    arenas = builtin_arenas()
    assert [a.name for a in arenas] == list(ARENA_NAMES)
    for arena in arenas:
        x0, x1, y0, y1 = arena.grid.extent_m
        assert arena.grid.resolution_m == 0.05
        assert (x1 - x0) <= 30
        assert (y1 - y0) <= 20
        assert len(arena.goals) == (5 if arena.name == "4" else 3)
        assert arena.script.clicks == (arena.name in ("3", "4"))


@pytest.mark.parametrize(
    ("text", "name"),
    [("1", "1"), ("S2", "2"), ("s3", "3"), ("scenario4", "4"), ("Scenario 1", "1")],
)
def test_names_are_normalised(text: str, name: str) -> None:
    assert normalize_arena_name(text) == name
    assert builtin_arena(text).name == name


def test_unknown_scenario_is_a_parameter_error() -> None:
    with pytest.raises(ParameterError, match="unknown scenario '7'"):
        builtin_arena("7")


def test_scenario2_euclidean_nearest_is_not_path_nearest() -> None:
    arena = builtin_arena("2")
    path, euclid = _start_lengths(arena)
    names = arena.goal_names
    assert names[int(np.argmin(euclid))] == "b"
    assert names[int(np.argmin(path))] == "c"
    assert arena.script.sequence == ("c",)


def test_scenario3_faces_b_while_a_is_as_far() -> None:
    arena = builtin_arena("3")
    path, _ = _start_lengths(arena)
    assert abs(path[0] - path[1]) < 0.5  # a and b about equally far by path
    s = arena.start
    bearing = [
        abs(math.remainder(math.atan2(g.y - s.y_m, g.x - s.x_m) - s.yaw_rad, math.tau))
        for g in arena.goals
    ]
    assert bearing[1] < math.radians(5) < bearing[0]
    assert arena.script.sequence == ("a", "b", "c")


def test_scenario1_goals_in_a_row_ahead() -> None:
    arena = builtin_arena("1")
    ys = [g.y for g in arena.goals]
    assert max(ys) - min(ys) < 0.5
    assert min(ys) > arena.start.y_m + 5
    assert arena.script.sequence == ("b", "a")
    assert arena.script.switch_at_progress is not None


def test_export_round_trips(tmp_path: Path) -> None:
    arena = builtin_arena("4")
    paths = export_arena(arena, tmp_path)
    grid = read_map(paths["map"])
    assert np.array_equal(grid.occupied, arena.grid.occupied)
    assert grid.resolution_m == pytest.approx(arena.grid.resolution_m)
    assert tuple(read_goals(paths["goals"])) == arena.goals
    start, extra = read_start(paths["start"])
    assert start == arena.start
    assert extra["random_goals"] == 2
    assert extra["clicks"] is True
    again = arena_from_files(paths["map"], arena.goals, start, arena.script)
    assert again.goal_names == arena.goal_names


def _open_grid() -> OccupancyGrid:
    occ = np.zeros((40, 40), dtype=np.int8)
    occ[10:20, 10:20] = 100
    return OccupancyGrid(occ, resolution_m=0.1)


def _open_arena(
    goals: tuple[Goal, ...], sequence: tuple[str, ...], costmap: CostmapParams = ERL_COSTMAP
) -> Arena:
    """An arena on the open grid, started at (3, 3) heading 0, with ``goals`` and ``sequence``."""
    start = StartPose(3.0, 3.0, 0.0)
    return Arena("x", "", _open_grid(), goals, start, IntentScript(sequence), costmap)


def test_goal_off_the_map() -> None:
    with pytest.raises(GoalError, match="off the map"):
        _open_arena((Goal("a", 0.5, 0.5), Goal("b", 9.0, 1.0)), ("a",))


def test_goal_in_an_obstacle() -> None:
    with pytest.raises(GoalError, match="in an obstacle"):
        _open_arena((Goal("a", 1.5, 1.5), Goal("b", 3.0, 0.5)), ("a",))


def test_start_in_an_obstacle() -> None:
    with pytest.raises(ParameterError, match="lies in an obstacle"):
        check_start(_open_grid(), StartPose(1.5, 1.5, 0.0))
    with pytest.raises(ParameterError, match="inscribed radius"):
        check_start(_open_grid(), StartPose(2.1, 1.5, 0.0), CostmapParams(0.3, 0.3))


def test_script_naming_unknown_goal() -> None:
    with pytest.raises(GoalError, match="names goal 'z'"):
        _open_arena((Goal("a", 0.5, 0.5), Goal("b", 3.0, 0.5)), ("z",), CostmapParams(0.1, 0.1))


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"sequence": ("a", "a")},
        {"sequence": ("a",), "random_goals": 2},
        {"sequence": ("a", "b"), "switch_at_progress": (0.8, 0.2)},
    ],
)
def test_bad_scripts(kwargs: dict[str, object]) -> None:
    with pytest.raises(ParameterError):
        IntentScript(**kwargs)  # type: ignore[arg-type]


def test_random_script_draws_distinct_goals() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        order, progress = IntentScript(random_goals=2).draw(("a", "b", "c", "d"), rng)
        assert len(set(order)) == 2
        assert progress is None
