"""Events CSV: intent changes and clicks of your own recordings, by time.

``boir replay --events FILE`` turns poses logged by any system (a pose table, or boir's own
``steps.csv``) into trials with this file beside them. One row per event::

    trial,t,kind,goal,x,y
    1,0.0,change,kitchen,,
    1,0.0,click,,3.2,1.5
    1,14.2,change,door,,
    1,15.0,click,door,,

* ``trial`` is the trial number (and an optional ``scenario`` column names the scenario;
  without it, a row applies to that trial number in every scenario);
* ``t`` is seconds on the pose table's time axis;
* ``kind`` is ``change`` (from ``t`` on, the operator's goal is ``goal``, a goal name) or
  ``click`` (the operator clicked a goal: ``goal`` names it, or ``x,y`` in metres is the
  clicked point, taken as the nearest goal).

The first change of a trial gives its first goal, whatever its time; each later change starts a
segment at the first step at or after its time, and a click belongs to the first step at or
after its time.

Examples
--------
>>> import tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "events.csv"
>>> _ = path.write_text("trial,t,kind,goal,x,y\\n1,0,change,a,,\\n1,2.5,change,b,,\\n"
...                     "1,2.5,click,,9.0,0.5\\n")
>>> events = read_events_csv(path)
>>> [(e.kind, e.t_s, e.goal, e.x_m) for e in events[(None, 1)]]
[('change', 0.0, 'a', None), ('change', 2.5, 'b', None), ('click', 2.5, None, 9.0)]
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from boir.errors import TrajectoryError, short_repr
from boir.io.files import read_regular_text
from boir.trial import Click, FloatArray, Goal

__all__ = ["EVENT_COLUMNS", "Event", "TrialEvents", "events_for", "read_events_csv"]

#: Columns every events CSV has (``scenario``, ``x`` and ``y`` are optional).
EVENT_COLUMNS = ("trial", "t", "kind", "goal")


@dataclass(frozen=True)
class Event:
    """One row of an events CSV (``goal`` None for a click given by ``x_m, y_m``)."""

    kind: str
    t_s: float
    goal: str | None = None
    x_m: float | None = None
    y_m: float | None = None
    line: int = 0


@dataclass(frozen=True)
class TrialEvents:
    """A trial's events as steps: truth goal indices, change steps and clicks."""

    truth_sequence: tuple[int, ...]
    change_steps: tuple[int, ...]
    clicks: tuple[Click, ...]


def _number(path: Path, line: int, column: str, text: str | None) -> float | None:
    if text is None or not text.strip():
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise TrajectoryError(
            f"{path}, line {line}, column {column}: expected a finite number, got "
            f"{short_repr(text)}"
        )
    return value


def read_events_csv(path: Path | str) -> dict[tuple[str | None, int], list[Event]]:
    """Read an events CSV: ``(scenario or None, trial) -> events`` in time order.

    Raises TrajectoryError naming the file, line and column for a missing column, a bad
    number, an unknown kind, a change without a goal, or a click with neither goal nor x,y.
    """
    path = Path(path)
    content = read_regular_text(path, error=TrajectoryError, what="events file")
    try:
        with io.StringIO(content, newline="") as handle:
            reader = csv.DictReader(handle)
            names = reader.fieldnames or []
            missing = [c for c in EVENT_COLUMNS if c not in names]
            if missing:
                raise TrajectoryError(
                    f"{path}: missing column {missing[0]!r} (expected "
                    f"{','.join(EVENT_COLUMNS)}[,x,y][,scenario])"
                )
            rows = list(reader)
    except csv.Error as err:
        raise TrajectoryError(f"{path}: cannot read ({err})") from err
    out: dict[tuple[str | None, int], list[Event]] = {}
    for line, row in enumerate(rows, start=2):
        try:
            trial = int(row["trial"])
        except (TypeError, ValueError):
            raise TrajectoryError(
                f"{path}, line {line}, column trial: expected an integer, got "
                f"{short_repr(row.get('trial'))}"
            ) from None
        scenario_text = (row.get("scenario") or "").strip()
        scenario = (
            None
            if not scenario_text
            else str(int(scenario_text))
            if scenario_text.isdigit()
            else scenario_text
        )
        t_s = _number(path, line, "t", row.get("t"))
        if t_s is None:
            raise TrajectoryError(f"{path}, line {line}, column t: expected a time in seconds")
        kind = (row.get("kind") or "").strip().lower()
        goal = (row.get("goal") or "").strip() or None
        x_m = _number(path, line, "x", row.get("x"))
        y_m = _number(path, line, "y", row.get("y"))
        if kind == "change" and goal is None:
            raise TrajectoryError(f"{path}, line {line}: a change needs the new goal's name")
        if kind == "click" and goal is None and (x_m is None or y_m is None):
            raise TrajectoryError(
                f"{path}, line {line}: a click needs a goal name or the point x,y"
            )
        if kind not in ("change", "click"):
            raise TrajectoryError(
                f"{path}, line {line}, column kind: expected 'change' or 'click', got "
                f"{short_repr(row.get('kind'))}"
            )
        out.setdefault((scenario, trial), []).append(Event(kind, t_s, goal, x_m, y_m, line))
    for events in out.values():
        events.sort(key=lambda e: (e.t_s, e.line))
    return out


def events_for(
    events: Mapping[tuple[str | None, int], Sequence[Event]],
    scenario: str,
    trial: int,
    time_s: FloatArray,
    goals: Sequence[Goal],
    *,
    source: str = "events file",
) -> TrialEvents | None:
    """A trial's events as steps (None if the file has none for it).

    Raises
    ------
    TrajectoryError
        A goal name not in ``goals``, no change giving the first goal, or an event after the
        trial's last step.
    """
    mine = list(events.get((scenario, trial), events.get((None, trial), ())))
    if not mine:
        return None
    names = [g.name for g in goals]
    t = np.asarray(time_s, dtype=np.float64)

    def index(name: str, event: Event) -> int:
        if name not in names:
            raise TrajectoryError(
                f"{source}, line {event.line}: goal {name!r} is not one of {', '.join(names)}"
            )
        return names.index(name)

    def step(event: Event) -> int:
        at = int(np.searchsorted(t, event.t_s - 1e-9, side="left"))
        if at >= t.size:
            raise TrajectoryError(
                f"{source}, line {event.line}: scenario {scenario} trial {trial}: event at "
                f"{event.t_s} s is after the last step ({t[-1]} s)"
            )
        return at

    changes = [e for e in mine if e.kind == "change"]
    if not changes:
        raise TrajectoryError(
            f"{source}: scenario {scenario} trial {trial}: no change event gives the first goal"
        )
    truth = [index(changes[0].goal or "", changes[0])]
    change_steps: list[int] = []
    for e in changes[1:]:
        s = max(step(e), 1)
        g = index(e.goal or "", e)
        if change_steps and s == change_steps[-1]:
            truth[-1] = g  # two changes at one step: the later one holds
        elif g != truth[-1]:
            change_steps.append(s)
            truth.append(g)
    clicks = []
    for e in (e for e in mine if e.kind == "click"):
        if e.goal is not None:
            g = index(e.goal, e)
        else:
            d = [math.hypot(goal.x - (e.x_m or 0.0), goal.y - (e.y_m or 0.0)) for goal in goals]
            g = int(np.argmin(d))
        clicks.append(Click(step(e), g))
    return TrialEvents(tuple(truth), tuple(change_steps), tuple(clicks))
