"""boir's own trial files: a folder of plain CSV tables and a JSON manifest (format version 2).

A trial folder holds::

    manifest.json      {"format": "boir-trials", "version": 2, "scenarios": {...}}
    trials.csv         scenario,trial,n_steps,goal_names,truth,change_steps,source
    steps.csv          scenario,trial,step,t,x,y,yaw
    observations.csv   scenario,trial,step,goal,angle_deg,path_m,euclid_m,term_deg
    events.csv         scenario,trial,step,kind,goal

Conventions:

- ``step`` counts from 0; ``t`` is seconds since the trial's first step; ``x``, ``y`` metres and
  ``yaw`` radians in the map frame (empty when the poses are unknown).
- ``goal`` is **1-based** (goal numbers as in the recordings), in the order of ``goal_names``.
- ``goal_names`` are separated by ``;``; ``truth`` is the sequence of true goal numbers joined
  by ``>`` (``2>1``, as ``ground_truth.csv``), switching at ``change_steps`` (``;``-separated; the
  step of a change counts for the new goal).
- ``observations.csv`` has one row per step and goal: the unsigned bearing ``angle_deg``
  (0..180), the planner path length ``path_m`` (``inf`` if unreachable), the straight-line
  distance ``euclid_m`` and ECF's ``term_deg`` (empty where not known).
- ``events.csv`` holds ``kind`` = ``change`` (the true goal becomes ``goal``) and ``click``
  (the operator selected ``goal``, AIRM's input), in step order; since version 2 also
  ``goal_added`` and ``goal_removed`` (the goal joins / leaves the goal set at that step; a goal
  whose first such event is ``goal_added`` is absent before it). ``goal_names`` then lists
  every goal the trial ever has, and ``observations.csv`` has rows only for the goals present
  at each step.
- Version 1 (no goal events) is still read.
- The manifest's ``scenarios`` maps each scenario to its ``goals`` (name, x, y in metres, and
  ``radius`` for a goal area), an optional ``map`` (a map_server YAML, relative to the folder)
  and a ``title``.

Every table is read directly by pandas (``pd.read_csv(folder / "observations.csv")``) or polars.
A reader of a newer version refuses older readers' files with a clear message; errors name the
file, line and field.

Examples
--------
>>> import tempfile, pathlib, numpy as np
>>> from boir.trial import Observations, Trial
>>> obs = Observations(angle_deg=[[5.0, 90.0], [4.0, 80.0]], path_m=[[2.0, 6.0], [1.5, 6.0]],
...                    euclid_m=[[2.0, 5.0], [1.5, 5.0]])
>>> trial = Trial("1", 1, ("a", "b"), np.array([0.0, 0.6]), obs, truth_sequence=(0,))
>>> folder = pathlib.Path(tempfile.mkdtemp()) / "trials"
>>> _ = save_trials(folder, [trial])
>>> back = load_trials(folder).trials[0]
>>> back.goal_names, back.observations.path_m.tolist()
(('a', 'b'), [[2.0, 6.0], [1.5, 6.0]])
"""

from __future__ import annotations

import csv
import io
import json
import math
from array import array
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, TrialFileError, short_repr
from boir.geometry.grid import OccupancyGrid
from boir.io.files import read_regular_text
from boir.trial import Click, Goal, GoalEvent, Observations, Trial, goal_presence

__all__ = [
    "EVENTS_HEADER",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "OBSERVATIONS_HEADER",
    "STEPS_HEADER",
    "TRIALS_HEADER",
    "ScenarioInfo",
    "TrialSet",
    "load_trials",
    "save_trials",
]

FORMAT_NAME = "boir-trials"
FORMAT_VERSION = 2
#: Versions this boir reads: 1 (fixed goal sets) and 2 (goal events).
READABLE_VERSIONS = (1, 2)

_OBS_NAMES = ("angle_deg", "path_m", "euclid_m", "term_deg")
TRIALS_HEADER = ("scenario", "trial", "n_steps", "goal_names", "truth", "change_steps", "source")
STEPS_HEADER = ("scenario", "trial", "step", "t", "x", "y", "yaw")
OBSERVATIONS_HEADER = (
    "scenario",
    "trial",
    "step",
    "goal",
    "angle_deg",
    "path_m",
    "euclid_m",
    "term_deg",
)
EVENTS_HEADER = ("scenario", "trial", "step", "kind", "goal")
_FILES = ("manifest.json", "trials.csv", "steps.csv", "observations.csv", "events.csv")


@dataclass(frozen=True)
class ScenarioInfo:
    """What the manifest says about one scenario.

    Attributes
    ----------
    name : str
    goals : tuple of Goal
        In index order (goal number k is ``goals[k - 1]``).
    map_path : str, optional
        A map_server YAML, relative to the trial folder (or absolute).
    title : str
    """

    name: str
    goals: tuple[Goal, ...]
    map_path: str | None = None
    title: str = ""


@dataclass(frozen=True)
class TrialSet:
    """Trials loaded from a trial folder, with the manifest's scenario information."""

    folder: Path
    trials: list[Trial]
    scenarios: dict[str, ScenarioInfo] = field(default_factory=dict)

    def map_grid(self, scenario: str) -> OccupancyGrid | None:
        """The occupancy grid the manifest references for ``scenario``, or None."""
        info = self.scenarios.get(scenario)
        if info is None or info.map_path is None:
            return None
        from boir.io.mapfile import read_map

        return read_map(self.folder / info.map_path)


def _num(value: float) -> str:
    # repr is the shortest text that reads back to the same float: bit-exact round trips.
    return repr(float(value))


def _floats(values: npt.ArrayLike) -> Any:
    """``values`` as (nested) lists of Python floats, whose repr :func:`_num` writes."""
    return np.asarray(values, dtype=np.float64).tolist()


def _writer(handle: TextIO) -> Any:
    return csv.writer(handle, lineterminator="\n")


def save_trials(
    folder: str | Path, trials: Sequence[Trial], scenarios: Mapping[str, ScenarioInfo] | None = None
) -> list[Path]:
    """Write ``trials`` as a trial folder (created if missing); returns the files written.

    Parameters
    ----------
    folder : str or Path
    trials : sequence of Trial
        (scenario, trial) pairs must be unique.
    scenarios : mapping, optional
        Goals, map reference and title per scenario, for the manifest.

    Raises
    ------
    TrialFileError
        Duplicate trials, or the folder cannot be written.
    """
    out = Path(folder)
    seen: set[tuple[str, int]] = set()
    for t in trials:
        key = (t.scenario, t.trial)
        if key in seen:
            raise TrialFileError(f"{out}: scenario {t.scenario} trial {t.trial} given twice")
        seen.add(key)
    manifest: dict[str, Any] = {"format": FORMAT_NAME, "version": FORMAT_VERSION, "scenarios": {}}
    for name, info in (scenarios or {}).items():
        manifest["scenarios"][name] = {
            "title": info.title,
            "map": info.map_path,
            "goals": [
                {
                    "name": g.name,
                    "x": g.x,
                    "y": g.y,
                    **({"radius": g.radius_m} if g.radius_m else {}),
                }
                for g in info.goals
            ],
        }
    try:
        out.mkdir(parents=True, exist_ok=True)
        paths = [out / name for name in _FILES]
        paths[0].write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
        with paths[1].open("w", newline="", encoding="utf-8") as handle:
            w = _writer(handle)
            w.writerow(TRIALS_HEADER)
            for t in trials:
                w.writerow(
                    [
                        t.scenario,
                        t.trial,
                        t.n_steps,
                        ";".join(t.goal_names),
                        ">".join(str(g + 1) for g in t.truth_sequence),
                        ";".join(str(s) for s in t.change_steps),
                        t.source,
                    ]
                )
        # The arrays as Python floats first (tolist), whose repr is what _num writes: the same
        # text as the values one by one, at a fraction of the cost.
        with paths[2].open("w", newline="", encoding="utf-8") as handle:
            w = _writer(handle)
            w.writerow(STEPS_HEADER)
            for t in trials:
                times = _floats(t.time_s)
                if t.poses is None:
                    w.writerows(
                        [t.scenario, t.trial, k, repr(s), "", "", ""] for k, s in enumerate(times)
                    )
                    continue
                w.writerows(
                    [t.scenario, t.trial, k, repr(s), repr(x), repr(y), repr(yaw)]
                    for k, (s, (x, y, yaw)) in enumerate(zip(times, _floats(t.poses), strict=True))
                )
        with paths[3].open("w", newline="", encoding="utf-8") as handle:
            w = _writer(handle)
            w.writerow(OBSERVATIONS_HEADER)
            for t in trials:
                o = t.observations
                present = t.present_per_step.tolist()
                angle, path, euclid = (_floats(a) for a in (o.angle_deg, o.path_m, o.euclid_m))
                term = None if o.term_deg is None else _floats(o.term_deg)
                w.writerows(
                    [
                        t.scenario,
                        t.trial,
                        k,
                        g + 1,
                        repr(angle[k][g]),
                        repr(path[k][g]),
                        repr(euclid[k][g]),
                        "" if term is None else repr(term[k][g]),
                    ]
                    for k in range(t.n_steps)
                    for g in range(t.n_goals)
                    if present[k][g]
                )
        with paths[4].open("w", newline="", encoding="utf-8") as handle:
            w = _writer(handle)
            w.writerow(EVENTS_HEADER)
            for t in trials:
                rows = [
                    (s, 0, "change", t.truth_sequence[i + 1] + 1)
                    for i, s in enumerate(t.change_steps)
                ]
                rows += [(c.step, 1, "click", c.goal + 1) for c in t.clicks]
                # Goal events before the change and click of their step (the true goal and a
                # clicked goal must be present).
                rows += [(e.step, -1, f"goal_{e.kind}", e.goal + 1) for e in t.goal_events]
                # Stable by step; a change before a click of the same step.
                for step, _, kind, goal in sorted(rows, key=lambda r: (r[0], r[1])):
                    w.writerow([t.scenario, t.trial, step, kind, goal])
    except OSError as err:
        raise TrialFileError(f"{out}: cannot write the trial files ({err})") from err
    return paths


# -- reading ----------------------------------------------------------------------------------
class _Rows:
    """CSV rows of one file, with line numbers and field errors that name both."""

    def __init__(self, path: Path, header: Sequence[str], required: bool = True) -> None:
        self.path = path
        self.header = tuple(header)
        self.required = required

    def __iter__(self) -> Iterator[tuple[int, dict[str, str]]]:
        if not (self.path.exists() or self.path.is_symlink()):
            if self.required:
                raise TrialFileError(f"{self.path}: file missing from the trial folder")
            return
        # Only a regular file of bounded size is read (never /dev/zero behind a symlink).
        text = read_regular_text(
            self.path, error=TrialFileError, what="trial file", encoding="utf-8-sig"
        )
        with io.StringIO(text, newline="") as handle:
            reader = csv.reader(handle)
            try:
                header = next(reader)
            except StopIteration:
                raise TrialFileError(
                    f"{self.path}: empty file, expected the header {','.join(self.header)}"
                ) from None
            except (csv.Error, UnicodeDecodeError) as err:
                raise TrialFileError(f"{self.path} line 1: not CSV text ({err})") from err
            missing = [h for h in self.header if h not in header]
            if missing:
                raise TrialFileError(
                    f"{self.path} line 1: header lacks column {missing[0]!r}; "
                    f"expected {','.join(self.header)}"
                )
            index = {name: header.index(name) for name in self.header}
            try:
                for row in reader:
                    line = reader.line_num
                    if not row or all(not cell.strip() for cell in row):
                        continue
                    if len(row) < len(header):
                        raise TrialFileError(
                            f"{self.path} line {line}: {len(row)} fields, expected {len(header)}"
                        )
                    yield line, {name: row[i].strip() for name, i in index.items()}
            except (csv.Error, UnicodeDecodeError) as err:
                raise TrialFileError(
                    f"{self.path} line {reader.line_num}: not CSV text ({err})"
                ) from err

    def fail(self, line: int, name: str, value: str, expected: str) -> TrialFileError:
        return TrialFileError(
            f"{self.path} line {line}, field {name}: expected {expected}, got {short_repr(value)}"
        )

    def integer(self, line: int, row: Mapping[str, str], name: str, minimum: int = 0) -> int:
        value = row[name]
        try:
            out = int(value)
        except ValueError:
            raise self.fail(line, name, value, "an integer") from None
        if out < minimum:
            raise self.fail(line, name, value, f"an integer >= {minimum}")
        return out

    def number(
        self,
        line: int,
        row: Mapping[str, str],
        name: str,
        *,
        allow_inf: bool = False,
        allow_empty: bool = False,
    ) -> float:
        value = row[name]
        if value == "" and allow_empty:
            return math.nan
        try:
            out = float(value)
        except ValueError:
            raise self.fail(line, name, value, "a number") from None
        if math.isnan(out) or (math.isinf(out) and not allow_inf):
            raise self.fail(
                line, name, value, "a finite number" if not allow_inf else "a number or inf"
            )
        return out


def _read_manifest(folder: Path) -> tuple[dict[str, ScenarioInfo], int]:
    path = folder / "manifest.json"
    if not folder.is_dir():
        raise TrialFileError(f"{folder}: not a trial folder (no such folder)")
    if not (path.exists() or path.is_symlink()):
        raise TrialFileError(f"{path}: missing; {folder} is not a boir trial folder")
    text = read_regular_text(path, error=TrialFileError, what="trial manifest")
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as err:
        raise TrialFileError(f"{path}: not valid JSON ({err})") from err
    if not isinstance(doc, dict) or doc.get("format") != FORMAT_NAME:
        got = doc.get("format") if isinstance(doc, dict) else doc
        raise TrialFileError(
            f"{path}, field format: expected {FORMAT_NAME!r}, got {short_repr(got)}"
        )
    version = doc.get("version")
    if isinstance(version, bool) or not isinstance(version, int):
        raise TrialFileError(
            f"{path}, field version: expected an integer, got {short_repr(version)}"
        )
    if version not in READABLE_VERSIONS:
        newer = " (written by a newer boir; upgrade boir)" if version > FORMAT_VERSION else ""
        raise TrialFileError(
            f"{path}: trial format version {version} is not supported{newer}; "
            f"this boir reads versions {', '.join(map(str, READABLE_VERSIONS))}"
        )
    scenarios = doc.get("scenarios", {})
    if not isinstance(scenarios, dict):
        raise TrialFileError(f"{path}, field scenarios: expected an object")
    out: dict[str, ScenarioInfo] = {}
    for name, info in scenarios.items():
        where = f"{path}, field scenarios.{name}"
        if not isinstance(info, dict):
            raise TrialFileError(f"{where}: expected an object")
        goals = []
        for k, g in enumerate(info.get("goals", [])):
            try:
                goals.append(
                    Goal(
                        str(g["name"]),
                        float(g["x"]),
                        float(g["y"]),
                        radius_m=float(g.get("radius", 0.0)),
                    )
                )
            except (KeyError, TypeError, ValueError, DataError) as err:
                raise TrialFileError(f"{where}.goals[{k}]: expected name, x, y ({err})") from err
        map_path = info.get("map")
        if map_path is not None and not isinstance(map_path, str):
            raise TrialFileError(
                f"{where}.map: expected a path or null, got {short_repr(map_path)}"
            )
        out[str(name)] = ScenarioInfo(str(name), tuple(goals), map_path, str(info.get("title", "")))
    return out, version


@dataclass
class _Draft:
    line: int
    goal_names: tuple[str, ...]
    n_steps: int
    truth: tuple[int, ...]
    change_steps: tuple[int, ...]
    source: str
    time_s: list[float] = field(default_factory=list)
    poses: list[tuple[float, float, float]] = field(default_factory=list)
    # observations as read, one entry per row (compact arrays, not a dense step x goal table:
    # its size must come from the data actually read, never from n_steps alone)
    obs_index: array[int] = field(default_factory=lambda: array("q"))
    obs_values: dict[str, array[float]] = field(
        default_factory=lambda: {name: array("d") for name in _OBS_NAMES}
    )
    clicks: list[Click] = field(default_factory=list)
    changes: list[tuple[int, int]] = field(default_factory=list)
    goal_events: list[GoalEvent] = field(default_factory=list)


def _split(text: str, sep: str) -> list[str]:
    return [] if text == "" else text.split(sep)


def _read_trials_csv(rows: _Rows) -> dict[tuple[str, int], _Draft]:
    drafts: dict[tuple[str, int], _Draft] = {}
    for line, row in rows:
        scenario = row["scenario"]
        if not scenario:
            raise rows.fail(line, "scenario", scenario, "a scenario name")
        trial = rows.integer(line, row, "trial", 0)
        n_steps = rows.integer(line, row, "n_steps", 1)
        names = tuple(_split(row["goal_names"], ";"))
        if len(names) < 2:
            raise rows.fail(
                line, "goal_names", row["goal_names"], "at least two ';'-separated goal names"
            )
        try:
            truth = tuple(int(g) - 1 for g in _split(row["truth"], ">"))
        except ValueError:
            raise rows.fail(line, "truth", row["truth"], "goal numbers joined by '>'") from None
        if not truth or any(not 0 <= g < len(names) for g in truth):
            raise rows.fail(
                line, "truth", row["truth"], f"goal numbers 1..{len(names)} joined by '>'"
            )
        try:
            changes = tuple(int(s) for s in _split(row["change_steps"], ";"))
        except ValueError:
            raise rows.fail(
                line, "change_steps", row["change_steps"], "step numbers separated by ';'"
            ) from None
        key = (scenario, trial)
        if key in drafts:
            raise TrialFileError(
                f"{rows.path} line {line}: scenario {scenario} trial {trial} "
                f"is listed twice (first on line {drafts[key].line})"
            )
        drafts[key] = _Draft(line, names, n_steps, truth, changes, row["source"])
    if not drafts:
        raise TrialFileError(f"{rows.path}: no trials listed")
    return drafts


def _draft_of(
    rows: _Rows, line: int, row: Mapping[str, str], drafts: Mapping[tuple[str, int], _Draft]
) -> _Draft:
    key = (row["scenario"], rows.integer(line, row, "trial", 0))
    draft = drafts.get(key)
    if draft is None:
        raise TrialFileError(
            f"{rows.path} line {line}: scenario {key[0]} trial {key[1]} is not listed in trials.csv"
        )
    return draft


def _step_of(rows: _Rows, line: int, row: Mapping[str, str], draft: _Draft) -> int:
    step = rows.integer(line, row, "step", 0)
    if step >= draft.n_steps:
        raise rows.fail(line, "step", row["step"], f"a step below n_steps = {draft.n_steps}")
    return step


def _goal_of(rows: _Rows, line: int, row: Mapping[str, str], draft: _Draft) -> int:
    """The 0-based goal index of a row's 1-based ``goal`` number."""
    goal = rows.integer(line, row, "goal", 1)
    if goal > len(draft.goal_names):
        raise rows.fail(line, "goal", row["goal"], f"a goal number 1..{len(draft.goal_names)}")
    return goal - 1


def load_trials(folder: str | Path) -> TrialSet:
    """Read a trial folder written by :func:`save_trials` (or by hand, following the format).

    Raises
    ------
    TrialFileError
        A file is missing or malformed (the message names file, line and field), or the format
        version is not one this boir reads.
    """
    root = Path(folder)
    scenarios, version = _read_manifest(root)
    drafts = _read_trials_csv(_Rows(root / "trials.csv", TRIALS_HEADER))

    steps = _Rows(root / "steps.csv", STEPS_HEADER)
    for line, row in steps:
        draft = _draft_of(steps, line, row, drafts)
        step = _step_of(steps, line, row, draft)
        if step != len(draft.time_s):
            raise steps.fail(
                line,
                "step",
                row["step"],
                f"step {len(draft.time_s)} (steps of a trial are listed in order, from 0)",
            )
        draft.time_s.append(steps.number(line, row, "t"))
        pose = tuple(steps.number(line, row, name, allow_empty=True) for name in ("x", "y", "yaw"))
        draft.poses.append((pose[0], pose[1], pose[2]))

    observations = _Rows(root / "observations.csv", OBSERVATIONS_HEADER)
    for line, row in observations:
        draft = _draft_of(observations, line, row, drafts)
        step = _step_of(observations, line, row, draft)
        goal = _goal_of(observations, line, row, draft)
        values = draft.obs_values
        for name in ("angle_deg", "euclid_m"):
            values[name].append(observations.number(line, row, name))
        values["path_m"].append(observations.number(line, row, "path_m", allow_inf=True))
        values["term_deg"].append(observations.number(line, row, "term_deg", allow_empty=True))
        draft.obs_index.append(step * len(draft.goal_names) + goal)

    events = _Rows(root / "events.csv", EVENTS_HEADER)
    for line, row in events:
        draft = _draft_of(events, line, row, drafts)
        step = _step_of(events, line, row, draft)
        goal = _goal_of(events, line, row, draft)
        if row["kind"] == "click":
            draft.clicks.append(Click(step, goal))
        elif row["kind"] == "change":
            draft.changes.append((step, goal))
        elif row["kind"] in ("goal_added", "goal_removed") and version >= 2:
            draft.goal_events.append(GoalEvent(step, row["kind"][5:], goal))
        else:
            expected = "'change' or 'click'" + (
                ", 'goal_added' or 'goal_removed'" if version >= 2 else " (version 1)"
            )
            raise events.fail(line, "kind", row["kind"], expected)

    trials = [_build(root, key, draft) for key, draft in drafts.items()]
    return TrialSet(folder=root, trials=trials, scenarios=scenarios)


def _observation_arrays(
    root: Path, key: tuple[str, int], d: _Draft, in_set: npt.NDArray[np.bool_] | None = None
) -> dict[str, np.ndarray]:
    """The dense ``(n_steps, n_goals)`` observation arrays of a trial whose rows are complete.

    Allocated only once every (step, goal) cell has a row, so their size is bounded by the rows
    actually read (a later row for the same cell replaces an earlier one). With ``in_set`` (the
    goals present at each step, version 2), exactly the cells of goals present have rows; the
    others are NaN.
    """
    n_goals = len(d.goal_names)
    index = np.frombuffer(d.obs_index, dtype=np.int64) if d.obs_index else np.zeros(0, np.int64)
    present = np.unique(index)
    expected = np.arange(d.n_steps * n_goals) if in_set is None else np.flatnonzero(in_set.ravel())
    if in_set is not None:
        extra = np.setdiff1d(present, expected)
        if extra.size:
            first = int(extra[0])
            raise TrialFileError(
                f"{root / 'observations.csv'}: scenario {key[0]} trial {key[1]} has an "
                f"observation of goal {first % n_goals + 1} at step {first // n_goals}, when the "
                "goal is not in the set"
            )
    if len(present) != len(expected):
        missing = np.setdiff1d(expected, present)
        first = int(missing[0]) if missing.size else 0
        raise TrialFileError(
            f"{root / 'observations.csv'}: scenario {key[0]} trial "
            f"{key[1]} has no angle_deg for step {first // n_goals}, goal {first % n_goals + 1}"
        )
    out: dict[str, np.ndarray] = {}
    for name in _OBS_NAMES:
        table = np.full(d.n_steps * n_goals, np.nan)
        table[index] = np.frombuffer(d.obs_values[name], dtype=np.float64)
        out[name] = table.reshape(d.n_steps, n_goals)
    return out


def _build(root: Path, key: tuple[str, int], d: _Draft) -> Trial:
    where = f"{root / 'trials.csv'} line {d.line} (scenario {key[0]}, trial {key[1]})"
    if len(d.time_s) != d.n_steps:
        raise TrialFileError(
            f"{where}: n_steps is {d.n_steps} but steps.csv has {len(d.time_s)} steps"
        )
    try:
        present = goal_presence(d.n_steps, d.goal_names, d.goal_events)
    except DataError as err:
        raise TrialFileError(
            f"{root / 'events.csv'}: scenario {key[0]} trial {key[1]}: {err}"
        ) from err
    obs_arrays = _observation_arrays(root, key, d, present if d.goal_events else None)
    term = obs_arrays["term_deg"]
    term_missing = np.isnan(term)[present]
    if term_missing.any() and not term_missing.all():
        raise TrialFileError(
            f"{root / 'observations.csv'}: scenario {key[0]} trial {key[1]}: "
            "term_deg is given for some rows but not all"
        )
    change_events = [s for s, _ in d.changes]
    if change_events and tuple(change_events) != d.change_steps:
        raise TrialFileError(
            f"{where}: change_steps {list(d.change_steps)} disagree with the "
            f"change events in events.csv at steps {change_events}"
        )
    for i, (_, goal) in enumerate(d.changes):
        if i + 1 < len(d.truth) and d.truth[i + 1] != goal:
            raise TrialFileError(
                f"{where}: change {i + 1} in events.csv goes to goal "
                f"{goal + 1}, but truth says {d.truth[i + 1] + 1}"
            )
    poses = np.asarray(d.poses, dtype=np.float64)
    if np.isnan(poses).all():
        pose_array = None
    elif np.isnan(poses).any():
        raise TrialFileError(
            f"{root / 'steps.csv'}: scenario {key[0]} trial {key[1]}: x, y, "
            "yaw are given for some steps but not all"
        )
    else:
        pose_array = poses
    try:
        obs = Observations(
            angle_deg=obs_arrays["angle_deg"],
            path_m=obs_arrays["path_m"],
            euclid_m=obs_arrays["euclid_m"],
            term_deg=None if term_missing.all() else term,
            present=present if d.goal_events else None,
        )
        return Trial(
            scenario=key[0],
            trial=key[1],
            goal_names=d.goal_names,
            time_s=np.asarray(d.time_s),
            observations=obs,
            truth_sequence=d.truth,
            change_steps=d.change_steps,
            clicks=tuple(sorted(d.clicks, key=lambda c: c.step)),
            poses=pose_array,
            source=d.source or str(root),
            goal_events=tuple(d.goal_events),
        )
    except DataError as err:
        raise TrialFileError(f"{where}: {err}") from err
