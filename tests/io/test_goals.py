"""Tests of boir.io.goals: goal-set YAML files."""

from __future__ import annotations

from pathlib import Path

import pytest

from boir.errors import GoalError
from boir.io.goals import GoalSet, read_goals, write_goals
from boir.trial import Goal

SCENARIO1 = """frame_id: map
goals:
  - {name: a, x: 24.4425258636, y: 12.7283153534}
  - {name: b, x: 29.08319664, y: 12.852309227}
  - {name: c, x: 33.7569503784, y: 12.5955343246}
"""


def test_read_scenario_format(tmp_path: Path) -> None:
    path = tmp_path / "scenario1.yaml"
    path.write_text(SCENARIO1)
    goals = read_goals(path)
    assert goals.frame_id == "map"
    assert goals.names == ("a", "b", "c")
    assert goals[1] == Goal("b", 29.08319664, 12.852309227)
    assert len(goals) == 3
    assert [g.name for g in goals] == ["a", "b", "c"]
    assert goals.index("c") == 2
    with pytest.raises(GoalError, match="no goal named 'z'"):
        goals.index("z")


def test_round_trip(tmp_path: Path) -> None:
    goals = GoalSet(
        (Goal("victim 1", 1.5, -2.0), Goal("a,b: c", 0.0, 3.25), Goal("7", 1e-3, 2.0)),
        frame_id="odom",
    )
    path = write_goals(goals, tmp_path / "g.yaml")
    assert read_goals(path) == goals


def test_default_frame_and_numeric_names(tmp_path: Path) -> None:
    path = tmp_path / "g.yaml"
    path.write_text("goals:\n  - {name: 1, x: 0, y: 0}\n  - {name: 2, x: 1, y: 0}\n")
    goals = read_goals(path)
    assert goals.frame_id == "map"
    assert goals.names == ("1", "2")


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("goals: [unclosed\n", "not valid YAML"),
        ("- a\n", "mapping"),
        ("frame_id: map\n", "field 'goals'"),
        ("goals: {a: 1}\n", "field 'goals'"),
        ("goals:\n  - {name: a, x: 0, y: 0}\n", "at least 2 goals"),
        (
            "goals:\n  - {name: a, x: 0, y: 0}\n  - {name: a, x: 1, y: 0}\n",
            r"goal 1 \('a'\): name already used by goal 0",
        ),
        (
            "goals:\n  - {name: a, x: 0, y: 0}\n  - {name: b, y: 0}\n",
            r"goal 1 \('b'\): missing field 'x'",
        ),
        (
            "goals:\n  - {name: a, x: 0, y: 0}\n  - {name: b, x: 1, y: abc}\n",
            r"goal 1 \('b'\): field 'y'",
        ),
        (
            "goals:\n  - {name: a, x: .nan, y: 0}\n  - {name: b, x: 1, y: 0}\n",
            r"goal 0 \('a'\): field 'x'",
        ),
        ("goals:\n  - {name: a, x: 0, y: 0}\n  - {x: 1, y: 0}\n", r"goal 1: field 'name'"),
        ("goals:\n  - {name: a, x: 0, y: 0}\n  - 5\n", "goal 1: expected a mapping"),
        ("goals:\n  - {name: a, x: 0, y: 0, z: 1}\n  - {name: b, x: 1, y: 0}\n", "unknown field"),
        ("goals:\n  - {name: a, x: true, y: 0}\n  - {name: b, x: 1, y: 0}\n", "field 'x'"),
        ("frame_id: 3\ngoals:\n  - {name: a, x: 0, y: 0}\n  - {name: b, x: 1, y: 0}\n", "frame_id"),
    ],
)
def test_bad_goal_files(tmp_path: Path, text: str, match: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(GoalError, match=match) as info:
        read_goals(path)
    assert "bad.yaml" in str(info.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(GoalError, match="cannot read"):
        read_goals(tmp_path / "none.yaml")


def test_goal_set_validation() -> None:
    with pytest.raises(GoalError, match="at least 2"):
        GoalSet((Goal("a", 0.0, 0.0),))
    with pytest.raises(GoalError, match="frame_id"):
        GoalSet((Goal("a", 0.0, 0.0), Goal("b", 0.0, 1.0)), frame_id="")


def test_one_parser_for_goal_files_and_goal_parameters(tmp_path: Path) -> None:
    from boir.io.goals import goals_from, goals_from_items

    path = tmp_path / "goals.yaml"
    path.write_text(SCENARIO1, encoding="utf-8")
    from_file = read_goals(path).goals
    items = [{"name": g.name, "x": g.x, "y": g.y} for g in from_file]
    assert goals_from(str(path)) == goals_from(path) == from_file
    assert goals_from(items) == goals_from_items(items, "goals") == from_file
    inline = "[" + ", ".join(f"{{name: {g.name}, x: {g.x!r}, y: {g.y!r}}}" for g in from_file) + "]"
    assert goals_from(inline) == from_file
    assert goals_from([from_file[0], items[1]]) == from_file[:2]  # Goal objects pass through
    # the same rules, and messages naming the item the way the caller names it
    with pytest.raises(GoalError, match=r"parameter goals: goals\[1\] \('b'\): field 'x': "):
        goals_from([items[0], {"name": "b", "x": "1.0", "y": 2.0}], "parameter goals")
    with pytest.raises(GoalError, match=r"goals: goal 0 \('a'\): unknown field\(s\) z"):
        goals_from_items([{"name": "a", "x": 1, "y": 2, "z": 3}], "goals")
    with pytest.raises(GoalError, match="goals: not valid YAML"):
        goals_from("[{name: a")
    with pytest.raises(GoalError, match="expected a goal YAML file or a list"):
        goals_from(3.5)
