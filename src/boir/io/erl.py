"""Reader of the published BOIR recordings, in the authors' ``data_collection`` layout.

The layout (docs/methods.md §2)::

    data_collection/
      data{S}/                       one folder per scenario S
        angle/angle{k}_{NN}.text     per goal k = 1..N and trial NN
        path/path{k}_{NN}.text
        euclidean/dis{k}_{NN}.text
        term/term{k}_{NN}.text
        change/change_{NN}.text      intent changes (S1, S3, S4)
        click/click_{NN}.text        operator clicks (S3, S4)

Every file holds a leading empty line and then ``ROS_time_ns,value`` rows. The step time axis
is column 0 of ``path1``; change and click times each equal exactly one of its timestamps, and
the change step counts for the new goal. The clicked goal is not recorded: the k-th click
selects the k-th goal of the truth sequence.

Truth comes from a CSV (``scenario,trial,goals[,source]``, goals 1-based and separated by
``>``) or from :data:`PUBLISHED_TRUTH`, the table of the 80 published trials.

Examples
--------
>>> PUBLISHED_TRUTH[("4", 1)]
(4, 3)
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

import numpy as np

from boir.errors import RecordingError, TruthError, short_repr
from boir.io.files import parse_finite, read_regular_text
from boir.trial import Click, IntArray, Observations, Trial

__all__ = [
    "PUBLISHED_TRUTH",
    "TruthTable",
    "discover",
    "parse_truth_sequence",
    "read_events",
    "read_recordings",
    "read_trial",
    "read_truth_csv",
    "read_value_file",
    "recorded_goal_count",
]

#: ``(scenario, trial) -> true goal sequence`` (1-based goal numbers, as in the recordings).
TruthTable = Mapping[tuple[str, int], tuple[int, ...]]

_S4_TRUTH = [
    "4>3",
    "2>5",
    "2>3",
    "5>4",
    "2>4",
    "1>5",
    "1>2",
    "2>5",
    "2>3",
    "5>3",
    "4>1",
    "2>5",
    "1>5",
    "1>3",
    "1>2",
    "3>5",
    "2>4",
    "5>4",
    "2>1",
    "5>1",
]


def _published() -> dict[tuple[str, int], tuple[int, ...]]:
    table: dict[tuple[str, int], tuple[int, ...]] = {}
    for trial in range(1, 21):
        table[("1", trial)] = (2, 1)
        table[("2", trial)] = (3,)
        table[("3", trial)] = (1, 2, 3)
        table[("4", trial)] = tuple(int(g) for g in _S4_TRUTH[trial - 1].split(">"))
    return table


#: Ground truth of the 80 published trials (docs/methods.md §2; S4 trials 16–19 inferred).
PUBLISHED_TRUTH: TruthTable = _published()

_KINDS = (("angle", "angle"), ("path", "path"), ("euclidean", "dis"), ("term", "term"))
_SCENARIO_DIR = re.compile(r"^data(\d+)$")


#: The largest time stamp a recording may hold, in ns (int64's largest value, year 2262).
_MAX_STAMP_NS = 2**63 - 1


def _parse_value_line(path: Path, number: int, line: str) -> tuple[int, float]:
    """One ``ROS_time_ns,value`` line of a recording file; RecordingError names the line."""

    def malformed() -> RecordingError:
        return RecordingError(
            f"{path}, line {number}: expected 'ROS_time_ns,value' with "
            f"numbers, got {short_repr(line.strip())}"
        )

    parts = line.split(",")
    try:
        if len(parts) != 2:
            raise ValueError(line)
        stamp = int(parts[0])
    except ValueError as err:
        raise malformed() from err
    value = parse_finite(
        parts[1],
        bad=malformed,
        not_finite=lambda: RecordingError(
            f"{path}, line {number}: value {short_repr(parts[1].strip())} is not a finite number"
        ),
    )
    if not 0 <= stamp <= _MAX_STAMP_NS:
        # ROS times are unsigned nanoseconds; numpy keeps them as int64
        raise RecordingError(
            f"{path}, line {number}: time {short_repr(parts[0].strip())} ns is outside "
            f"0..{_MAX_STAMP_NS} (a ROS time in nanoseconds)"
        )
    return stamp, value


def read_value_file(path: Path) -> tuple[IntArray, np.ndarray]:
    """Read one recording file: ``(times_ns, values)``.

    Raises RecordingError naming the file and line for a missing file, a malformed row or a
    non-finite value, and for a file without rows.
    """
    text = read_regular_text(path, error=RecordingError, what="recording file")
    times: list[int] = []
    values: list[float] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        stamp, value = _parse_value_line(path, number, line)
        times.append(stamp)
        values.append(value)
    if not times:
        raise RecordingError(f"{path}: no 'ROS_time_ns,value' rows")
    return np.asarray(times, dtype=np.int64), np.asarray(values, dtype=np.float64)


def parse_truth_sequence(text: str, *, where: str) -> tuple[int, ...]:
    """Parse ``"2>1"`` into ``(2, 1)`` (1-based goal numbers); TruthError names ``where``."""
    try:
        goals = tuple(int(part) for part in text.strip().split(">"))
    except ValueError as err:
        raise TruthError(
            f"{where}: goals {short_repr(text)}: expected 1-based goal numbers "
            "separated by '>', like 2>1"
        ) from err
    if any(g < 1 for g in goals):
        raise TruthError(f"{where}: goals {short_repr(text)}: goal numbers start at 1")
    return goals


def read_truth_csv(path: Path) -> dict[tuple[str, int], tuple[int, ...]]:
    """Read a truth CSV with columns ``scenario,trial,goals`` (``source`` optional)."""
    text = read_regular_text(path, error=TruthError, what="truth file")
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        rows = list(reader)
        header = reader.fieldnames
    except csv.Error as err:
        raise TruthError(f"{path}: cannot read ({err})") from err
    if not header:
        raise TruthError(f"{path}: empty file; expected a header row scenario,trial,goals")
    missing_columns = [c for c in ("scenario", "trial", "goals") if c not in header]
    if missing_columns:
        raise TruthError(
            f"{path}: no column {missing_columns[0]!r} in the header {','.join(header)} "
            "(expected scenario,trial,goals)"
        )
    if not rows:
        raise TruthError(f"{path}: no rows after the header")
    table: dict[tuple[str, int], tuple[int, ...]] = {}
    for number, row in enumerate(rows, start=2):
        missing = [c for c in ("scenario", "trial", "goals") if not row.get(c)]
        if missing:
            raise TruthError(
                f"{path}, line {number}: missing field {missing[0]!r} (expected "
                "columns scenario,trial,goals)"
            )
        try:
            key = (str(int(row["scenario"])), int(row["trial"]))
        except ValueError as err:
            raise TruthError(
                f"{path}, line {number}: scenario and trial must be integers, got "
                f"{short_repr(row['scenario'])}, {short_repr(row['trial'])}"
            ) from err
        if key in table:
            raise TruthError(
                f"{path}, line {number}: scenario {key[0]} trial {key[1]} appears twice"
            )
        table[key] = parse_truth_sequence(row["goals"], where=f"{path}, line {number}")
    return table


def _scenario_dirs(data_dir: Path) -> dict[str, Path]:
    if not data_dir.is_dir():
        raise RecordingError(
            f"{data_dir}: folder not found (expected the authors' "
            "data_collection folder, holding data1 .. data4)"
        )
    own = _SCENARIO_DIR.match(data_dir.name)
    if own and (data_dir / "path").is_dir():
        return {str(int(own.group(1))): data_dir}
    found = {
        str(int(m.group(1))): child
        for child in data_dir.iterdir()
        if child.is_dir() and (m := _SCENARIO_DIR.match(child.name))
    }
    if not found:
        raise RecordingError(f"{data_dir}: no scenario folders data1, data2, ... found")
    return dict(sorted(found.items(), key=lambda kv: int(kv[0])))


def _trial_numbers(scenario_dir: Path) -> list[int]:
    pattern = re.compile(r"^path1_(\d+)\.text$")
    folder = scenario_dir / "path"
    if not folder.is_dir():
        raise RecordingError(f"{folder}: folder not found")
    numbers = sorted(int(m.group(1)) for f in folder.iterdir() if (m := pattern.match(f.name)))
    if not numbers:
        raise RecordingError(f"{folder}: no path1_NN.text files")
    return numbers


def discover(data_dir: Path) -> dict[str, list[int]]:
    """Scenarios and their trial numbers found under ``data_dir``."""
    return {s: _trial_numbers(d) for s, d in _scenario_dirs(Path(data_dir)).items()}


def _goal_count(scenario_dir: Path, tag: str) -> int:
    pattern = re.compile(rf"^angle(\d+)_{tag}\.text$")
    goals = sorted(
        int(m.group(1))
        for f in (scenario_dir / "angle").glob(f"angle*_{tag}.text")
        if (m := pattern.match(f.name))
    )
    if len(goals) < 2 or goals != list(range(1, len(goals) + 1)):
        raise RecordingError(
            f"{scenario_dir / 'angle'}: expected angle1_{tag}.text .. "
            f"angleN_{tag}.text with N >= 2, found goals {goals}"
        )
    return len(goals)


def _event_steps(path: Path, axis: IntArray, axis_file: Path) -> list[int]:
    if not path.exists():
        return []
    times, _ = read_value_file(path)
    steps: list[int] = []
    for stamp in times:
        where = np.flatnonzero(axis == stamp)
        if len(where) != 1:
            raise RecordingError(
                f"{path}: event time {stamp} matches {len(where)} timestamps "
                f"of {axis_file} (expected exactly one)"
            )
        steps.append(int(where[0]))
    if steps != sorted(steps):
        raise RecordingError(f"{path}: event times are not in increasing order")
    return steps


def recorded_goal_count(data_dir: Path | str, scenario: str, trial: int) -> int:
    """How many goals a recorded trial has (its ``angle{k}_NN.text`` files)."""
    dirs = _scenario_dirs(Path(data_dir))
    if scenario not in dirs:
        raise RecordingError(f"{data_dir}: no folder data{scenario}")
    return _goal_count(dirs[scenario], f"{trial:02d}")


def read_events(data_dir: Path | str, scenario: str, trial: int) -> tuple[list[int], list[int]]:
    """The change steps and click steps of one recorded trial (``([], [])`` if it has none).

    Steps index the rows of ``path1``, whose time column is the step axis.
    """
    dirs = _scenario_dirs(Path(data_dir))
    if scenario not in dirs:
        raise RecordingError(f"{data_dir}: no folder data{scenario}")
    folder = dirs[scenario]
    tag = f"{trial:02d}"
    axis_file = folder / "path" / f"path1_{tag}.text"
    axis, _ = read_value_file(axis_file)
    changes = _event_steps(folder / "change" / f"change_{tag}.text", axis, axis_file)
    clicks = _event_steps(folder / "click" / f"click_{tag}.text", axis, axis_file)
    return changes, clicks


#: Admissible value ranges per kind of file (docs/methods.md §1): angles are unsigned bearings.
_RANGES = {
    "angle": (0.0, 180.0, "angle (degrees)"),
    "path": (0.0, math.inf, "path length (m)"),
    "euclidean": (0.0, math.inf, "distance (m)"),
}


def _check_range(path: Path, kind: str, times: IntArray, values: np.ndarray) -> None:
    if kind not in _RANGES:
        return
    low, high, what = _RANGES[kind]
    bad = np.flatnonzero((values < low - 1e-9) | (values > high + 1e-9))
    if bad.size:
        row = int(bad[0])
        raise RecordingError(
            f"{path}, row {row + 1} (time {int(times[row])}): {what} {float(values[row])!r} is "
            f"outside {low:g}..{high:g}"
        )


def read_trial(scenario_dir: Path, scenario: str, trial: int, truth: tuple[int, ...]) -> Trial:
    """Read one trial of one scenario folder; ``truth`` is its 1-based goal sequence."""
    tag = f"{trial:02d}"
    n_goals = _goal_count(scenario_dir, tag)
    columns: dict[str, np.ndarray] = {}
    n_rows: int | None = None
    first_file: Path | None = None
    axis = np.zeros(0, dtype=np.int64)
    for folder, prefix in _KINDS:
        per_goal = []
        for k in range(1, n_goals + 1):
            path = scenario_dir / folder / f"{prefix}{k}_{tag}.text"
            times, values = read_value_file(path)
            if n_rows is None:
                n_rows, first_file = len(values), path
            elif len(values) != n_rows:
                raise RecordingError(
                    f"{path}: {len(values)} rows, but {first_file} has "
                    f"{n_rows}; every per-goal file of a trial has one row "
                    "per step"
                )
            if folder == "path" and k == 1:
                axis = times
            _check_range(path, folder, times, values)
            per_goal.append(values)
        columns[folder] = np.stack(per_goal, axis=1)
    axis_file = scenario_dir / "path" / f"path1_{tag}.text"
    where = f"scenario {scenario} trial {trial}"
    bad = [g for g in truth if g > n_goals]
    if bad:
        raise TruthError(
            f"{where}: truth {'>'.join(map(str, truth))} names goal {bad[0]}, but "
            f"the scenario has goals 1..{n_goals}"
        )
    change_file = scenario_dir / "change" / f"change_{tag}.text"
    changes = _event_steps(change_file, axis, axis_file)
    if len(truth) != len(changes) + 1:
        # The truth switches at the change steps, in order: one goal more than changes. A
        # mismatch either way would score against a wrong truth, so it is an error.
        found = (
            f"{len(changes)} changes in {change_file}"
            if change_file.exists()
            else (f"no change file ({change_file} is missing)")
        )
        raise TruthError(
            f"{where}: truth {'>'.join(map(str, truth))} has {len(truth)} goals, but the "
            f"recording has {found}; expected {len(changes) + 1} truth goals"
        )
    click_steps = _event_steps(scenario_dir / "click" / f"click_{tag}.text", axis, axis_file)
    if len(click_steps) > len(truth):
        raise TruthError(
            f"{where}: {len(click_steps)} clicks but only {len(truth)} truth goals "
            "(the k-th click selects the k-th truth goal)"
        )
    clicks = tuple(Click(step=s, goal=truth[k] - 1) for k, s in enumerate(click_steps))
    observations = Observations(
        angle_deg=columns["angle"],
        path_m=columns["path"],
        euclid_m=columns["euclidean"],
        term_deg=columns["term"],
    )
    time_s = (axis - axis[0]).astype(np.float64) / 1e9
    if (np.diff(time_s) < 0).any():
        raise RecordingError(f"{axis_file}: timestamps go backwards")
    return Trial(
        scenario=scenario,
        trial=trial,
        goal_names=tuple(chr(ord("a") + k) if k < 26 else f"g{k + 1}" for k in range(n_goals)),
        time_s=time_s,
        observations=observations,
        truth_sequence=tuple(g - 1 for g in truth),
        change_steps=tuple(changes),
        clicks=clicks,
        source=str(scenario_dir),
    )


def read_recordings(
    data_dir: Path | str,
    *,
    scenarios: Iterable[str] | None = None,
    trials: Iterable[int] | None = None,
    truth: TruthTable | None = None,
    progress: Callable[[Trial], object] | None = None,
) -> list[Trial]:
    """Read every (or the chosen) trial under ``data_dir`` into :class:`~boir.trial.Trial`.

    Parameters
    ----------
    data_dir : path
        The ``data_collection`` folder (or one ``data{S}`` folder).
    scenarios, trials : optional
        Subsets to read; default all found.
    truth : mapping, optional
        ``(scenario, trial) -> 1-based goal sequence``; default :data:`PUBLISHED_TRUTH`.
    progress : callable, optional
        Called with each trial once it is read (for progress bars).
    """
    table = PUBLISHED_TRUTH if truth is None else truth
    dirs = _scenario_dirs(Path(data_dir))
    wanted = None if scenarios is None else [str(s) for s in scenarios]
    if wanted is not None:
        missing = [s for s in wanted if s not in dirs]
        if missing:
            raise RecordingError(
                f"{data_dir}: no folder data{missing[0]} (found "
                f"{', '.join('data' + s for s in dirs)})"
            )
    chosen_trials = None if trials is None else {int(t) for t in trials}
    out: list[Trial] = []
    for scenario, folder in dirs.items():
        if wanted is not None and scenario not in wanted:
            continue
        for trial in _trial_numbers(folder):
            if chosen_trials is not None and trial not in chosen_trials:
                continue
            sequence = table.get((scenario, trial))
            if sequence is None:
                raise TruthError(
                    f"no ground truth for scenario {scenario} trial {trial}; give "
                    "a truth CSV (columns scenario,trial,goals)"
                )
            out.append(read_trial(folder, scenario, trial, sequence))
            if progress is not None:
                progress(out[-1])
    if not out:
        raise RecordingError(f"{data_dir}: no trials matched the chosen scenarios and trials")
    return out
