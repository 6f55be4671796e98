"""Read and write goal-set YAML files.

The format is that of ``../shared/erl/goals/scenario1.yaml``::

    frame_id: map
    goals:
      - {name: a, x: 24.4425258636, y: 12.7283153534}
      - {name: b, x: 29.08319664, y: 12.852309227}

Goals are listed in index order (0-based in memory, goal numbers 1..N in the recordings); at
least two goals with unique, non-empty names. ``frame_id`` is optional (default ``map``).

Examples
--------
>>> import tempfile, pathlib
>>> from boir.trial import Goal
>>> path = pathlib.Path(tempfile.mkdtemp()) / "goals.yaml"
>>> _ = write_goals(GoalSet((Goal("a", 1.0, 2.0), Goal("b", 3.0, 4.5))), path)
>>> read_goals(path).names
('a', 'b')
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from boir.errors import DataError, GoalError
from boir.trial import Goal

__all__ = ["GoalSet", "parse_goals", "read_goals", "write_goals"]


@dataclass(frozen=True)
class GoalSet:
    """An ordered set of N ≥ 2 named goals in one frame.

    Parameters
    ----------
    goals : tuple of Goal
    frame_id : str
        The frame the coordinates are in (``"map"``).
    source : str
        Where the set came from, for messages.

    Examples
    --------
    >>> gs = GoalSet((Goal("a", 0.0, 0.0), Goal("b", 1.0, 0.0)))
    >>> len(gs), gs.index("b")
    (2, 1)
    """

    goals: tuple[Goal, ...]
    frame_id: str = "map"
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        where = self.source or "goal set"
        goals = tuple(self.goals)
        object.__setattr__(self, "goals", goals)
        if len(goals) < 2:
            raise GoalError(f"{where}: expected at least 2 goals, got {len(goals)}")
        seen: dict[str, int] = {}
        for k, goal in enumerate(goals):
            if not isinstance(goal, Goal):
                raise GoalError(f"{where}: goal {k}: expected a Goal, got {goal!r}")
            if goal.name in seen:
                raise GoalError(
                    f"{where}: goal {k} ({goal.name!r}): name already used by goal "
                    f"{seen[goal.name]}"
                )
            seen[goal.name] = k
        if not isinstance(self.frame_id, str) or not self.frame_id:
            raise GoalError(
                f"{where}: frame_id: expected a non-empty string, got {self.frame_id!r}"
            )

    def __len__(self) -> int:
        return len(self.goals)

    def __iter__(self) -> Iterator[Goal]:
        return iter(self.goals)

    def __getitem__(self, index: int) -> Goal:
        return self.goals[index]

    @property
    def names(self) -> tuple[str, ...]:
        """Goal names in index order."""
        return tuple(g.name for g in self.goals)

    def index(self, name: str) -> int:
        """0-based index of the goal called ``name`` (:class:`GoalError` if there is none)."""
        for k, goal in enumerate(self.goals):
            if goal.name == name:
                return k
        raise GoalError(
            f"{self.source or 'goal set'}: no goal named {name!r}; goals are "
            f"{', '.join(self.names)}"
        )


def _goal_from(item: Any, k: int, where: Path) -> Goal:
    label = f"goal {k}"
    if not isinstance(item, dict):
        raise GoalError(f"{where}: {label}: expected a mapping with name, x, y, got {item!r}")
    name = item.get("name")
    if isinstance(name, (int, float)) and not isinstance(name, bool):
        name = str(name)
    if not isinstance(name, str) or not name:
        raise GoalError(
            f"{where}: {label}: field 'name': expected a non-empty string, got {name!r}"
        )
    label = f"goal {k} ({name!r})"
    values: list[float] = []
    for axis in ("x", "y"):
        if axis not in item:
            raise GoalError(f"{where}: {label}: missing field {axis!r}")
        value = item[axis]
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise GoalError(
                f"{where}: {label}: field {axis!r}: expected a finite number, got {value!r}"
            )
        values.append(float(value))
    radius = item.get("radius", 0.0)
    if (
        isinstance(radius, bool)
        or not isinstance(radius, (int, float))
        or not (math.isfinite(radius) and radius >= 0)
    ):
        raise GoalError(
            f"{where}: {label}: field 'radius': expected a finite number of metres >= 0, "
            f"got {radius!r}"
        )
    unknown = set(item) - {"name", "x", "y", "radius"}
    if unknown:
        raise GoalError(
            f"{where}: {label}: unknown field(s) {', '.join(sorted(map(str, unknown)))}"
            "; expected name, x, y and optionally radius"
        )
    try:
        return Goal(name, values[0], values[1], radius_m=float(radius))
    except DataError as err:  # pragma: no cover - checked above
        raise GoalError(f"{where}: {label}: {err}") from err


def read_goals(path: str | Path) -> GoalSet:
    """Read a goal-set YAML file.

    Raises
    ------
    GoalError
        Missing or unreadable file, bad YAML, missing ``goals`` list, a goal without a name or
        with a non-numeric coordinate, duplicate names, or fewer than two goals — naming the
        file, the goal's index and name, and the field.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as err:
        raise GoalError(f"{p}: cannot read goal file: {err.strerror or err}") from err
    except UnicodeDecodeError as err:
        raise GoalError(f"{p}: goal file is not UTF-8 text") from err
    return parse_goals(text, source=str(p))


def parse_goals(text: str, source: str = "<goal document>") -> GoalSet:
    """Parse a goal-file YAML document given as text (what :func:`read_goals` reads, what the
    live nodes' ``~goals`` topic carries); errors name ``source``.

    Examples
    --------
    >>> gs = parse_goals("goals: [{name: a, x: 1, y: 2, radius: 0.5}, {name: b, x: 3, y: 4}]")
    >>> [(g.name, g.radius_m) for g in gs]
    [('a', 0.5), ('b', 0.0)]
    """
    p = Path(source)
    if not isinstance(text, str):
        raise GoalError(f"{source}: expected a YAML document as text, got {type(text).__name__}")
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise GoalError(f"{p}: not valid YAML: {err}") from err
    if not isinstance(doc, dict):
        raise GoalError(f"{p}: expected a mapping with fields frame_id and goals")
    frame_id = doc.get("frame_id", "map")
    if not isinstance(frame_id, str) or not frame_id:
        raise GoalError(f"{p}: field 'frame_id': expected a non-empty string, got {frame_id!r}")
    items = doc.get("goals")
    if not isinstance(items, list):
        raise GoalError(
            f"{p}: field 'goals': expected a list of {{name, x, y}}, got {type(items).__name__}"
        )
    goals = tuple(_goal_from(item, k, p) for k, item in enumerate(items))
    return GoalSet(goals, frame_id=frame_id, source=source)


def write_goals(goals: GoalSet, path: str | Path) -> Path:
    """Write ``goals`` in the format :func:`read_goals` reads; returns the path."""
    p = Path(path)
    doc = {
        "frame_id": goals.frame_id,
        "goals": [
            {"name": g.name, "x": g.x, "y": g.y, **({"radius": g.radius_m} if g.radius_m else {})}
            for g in goals
        ],
    }
    text = yaml.safe_dump(doc, default_flow_style=None, sort_keys=False, width=200)
    try:
        p.write_text(text, encoding="utf-8")
    except OSError as err:
        raise GoalError(f"{p}: cannot write goal file: {err.strerror or err}") from err
    return p
