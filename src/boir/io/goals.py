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
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from boir.errors import DataError, GoalError, short_repr
from boir.io.yamlfile import load_yaml_file, parse_yaml
from boir.trial import Goal, is_length

__all__ = ["GoalSet", "goals_from", "goals_from_items", "parse_goals", "read_goals", "write_goals"]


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
                raise GoalError(f"{where}: goal {k}: expected a Goal, got {short_repr(goal)}")
            if goal.name in seen:
                raise GoalError(
                    f"{where}: goal {k} ({short_repr(goal.name)}): name already used by goal "
                    f"{seen[goal.name]}"
                )
            seen[goal.name] = k
        if not isinstance(self.frame_id, str) or not self.frame_id:
            raise GoalError(
                f"{where}: frame_id: expected a non-empty string, got {short_repr(self.frame_id)}"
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
            f"{self.source or 'goal set'}: no goal named {short_repr(name)}; goals are "
            f"{', '.join(self.names)}"
        )


def _goal_from(item: Any, k: int, where: str | Path, label_format: str = "goal {k}") -> Goal:
    if isinstance(item, Goal):
        return item
    label = label_format.format(k=k)
    if not isinstance(item, Mapping):
        raise GoalError(
            f"{where}: {label}: expected a mapping with name, x, y, got {short_repr(item)}"
        )
    name = item.get("name")
    if isinstance(name, (int, float)) and not isinstance(name, bool):
        name = str(name)
    if not isinstance(name, str) or not name:
        raise GoalError(
            f"{where}: {label}: field 'name': expected a non-empty string, got {short_repr(name)}"
        )
    label = f"{label} ({short_repr(name)})"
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
                f"{where}: {label}: field {axis!r}: expected a finite number, "
                f"got {short_repr(value)}"
            )
        values.append(float(value))
    # ``radius`` in files; ``radius_m`` as the Goal dataclass names it (its dict form).
    radius = item.get("radius", item.get("radius_m", 0.0))
    if not is_length(radius):
        raise GoalError(
            f"{where}: {label}: field 'radius': expected a finite number of metres >= 0, "
            f"got {radius!r}"
        )
    unknown = set(item) - {"name", "x", "y", "radius", "radius_m"}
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
    doc = load_yaml_file(p, error=GoalError, what="goal file")
    return _goal_set(doc, p, str(p))


def parse_goals(text: str, source: str = "<goal document>") -> GoalSet:
    """Parse a goal-file YAML document given as text (what :func:`read_goals` reads, what the
    live nodes' ``~goals`` topic carries), with the same YAML limits; errors name ``source``.

    Examples
    --------
    >>> gs = parse_goals("goals: [{name: a, x: 1, y: 2, radius: 0.5}, {name: b, x: 3, y: 4}]")
    >>> [(g.name, g.radius_m) for g in gs]
    [('a', 0.5), ('b', 0.0)]
    """
    if not isinstance(text, str):
        raise GoalError(f"{source}: expected a YAML document as text, got {type(text).__name__}")
    doc = parse_yaml(text, where=source, error=GoalError)
    return _goal_set(doc, Path(source), source)


def _goal_set(doc: object, p: Path, source: str) -> GoalSet:
    if not isinstance(doc, dict):
        raise GoalError(f"{p}: expected a mapping with fields frame_id and goals")
    frame_id = doc.get("frame_id", "map")
    if not isinstance(frame_id, str) or not frame_id:
        raise GoalError(
            f"{p}: field 'frame_id': expected a non-empty string, got {short_repr(frame_id)}"
        )
    items = doc.get("goals")
    if not isinstance(items, list):
        raise GoalError(
            f"{p}: field 'goals': expected a list of {{name, x, y}}, got {type(items).__name__}"
        )
    goals = tuple(_goal_from(item, k, p) for k, item in enumerate(items))
    return GoalSet(goals, frame_id=frame_id, source=source)


def goals_from_items(
    items: Sequence[object], where: str, *, label_format: str = "goal {k}"
) -> tuple[Goal, ...]:
    """Goals from a list of ``{name, x, y}`` mappings (or :class:`~boir.trial.Goal` objects).

    The same rules as a goal file's ``goals`` list (:func:`read_goals`); ``label_format``
    names an item in messages (``"goals[{k}]"`` for a ROS parameter).

    Examples
    --------
    >>> goals_from_items([{"name": "a", "x": 1, "y": 2}], "goals")
    (Goal(name='a', x=1.0, y=2.0),)
    >>> goals_from_items([{"name": "a"}], "parameter goals", label_format="goals[{k}]")
    Traceback (most recent call last):
    ...
    boir.errors.GoalError: parameter goals: goals[0] ('a'): missing field 'x'
    """
    return tuple(_goal_from(item, k, where, label_format) for k, item in enumerate(items))


def goals_from(value: object, where: str = "goals") -> tuple[Goal, ...]:
    """Goals from a goal file path, an inline YAML list (text) or a list of ``{name, x, y}``.

    This is how a node's ``goals`` parameter is read: ROS 1 passes a list of mappings or a
    file name, ROS 2 (whose parameters hold no lists of mappings) a file name or the list
    written inline as YAML text.

    Raises
    ------
    GoalError
        Naming ``where`` and the goal at fault.
    """
    if isinstance(value, str) and value.lstrip().startswith("["):
        value = parse_yaml(value, where=where, error=GoalError)
    if isinstance(value, (str, Path)):
        return read_goals(Path(value)).goals
    if isinstance(value, Sequence):
        return goals_from_items(value, where, label_format=where.rpartition(" ")[2] + "[{k}]")
    raise GoalError(
        f"{where}: expected a goal YAML file or a list of {{name, x, y}}, got {short_repr(value)}"
    )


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
