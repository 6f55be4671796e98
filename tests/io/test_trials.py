"""boir's trial folders: bit-exact round trips, readable as plain CSV, clear errors."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from boir.errors import TrialFileError
from boir.io.trials import (
    FORMAT_VERSION,
    OBSERVATIONS_HEADER,
    ScenarioInfo,
    load_trials,
    save_trials,
)
from boir.sim.arenas import builtin_arena
from boir.sim.operator import simulate_trials
from boir.trial import Click, Goal, Observations, Trial


def _equal(a: Trial, b: Trial) -> None:
    assert (a.scenario, a.trial, a.goal_names) == (b.scenario, b.trial, b.goal_names)
    assert (a.truth_sequence, a.change_steps, a.clicks) == (
        b.truth_sequence,
        b.change_steps,
        b.clicks,
    )
    assert np.array_equal(a.time_s, b.time_s)
    for name in ("angle_deg", "path_m", "euclid_m", "term_deg"):
        x, y = getattr(a.observations, name), getattr(b.observations, name)
        assert (x is None and y is None) or np.array_equal(x, y), name
    if a.poses is None or b.poses is None:
        assert a.poses is None
        assert b.poses is None
    else:
        assert np.array_equal(a.poses, b.poses)


@pytest.fixture(scope="module")
def simulated() -> list[Trial]:
    return simulate_trials(builtin_arena("4"), 2, np.random.default_rng(1)) + simulate_trials(
        builtin_arena("1"), 1, np.random.default_rng(1)
    )


def test_round_trip_is_bit_exact(tmp_path: Path, simulated: list[Trial]) -> None:
    info = {"4": ScenarioInfo("4", builtin_arena("4").goals, "maps/scenario4.yaml", "t")}
    save_trials(tmp_path / "t", simulated, info)
    loaded = load_trials(tmp_path / "t")
    assert len(loaded.trials) == len(simulated)
    for a, b in zip(simulated, loaded.trials, strict=True):
        _equal(a, b)
    assert loaded.scenarios["4"].goals == builtin_arena("4").goals
    assert loaded.scenarios["4"].map_path == "maps/scenario4.yaml"


def _minimal(**overrides: object) -> Trial:
    obs = Observations(
        angle_deg=np.array([[5.0, 90.0], [4.0, 80.0], [3.0, 70.0]]),
        path_m=np.array([[2.0, np.inf], [1.5, 6.0], [1.0, 6.0]]),
        euclid_m=np.array([[2.0, 5.0], [1.5, 5.0], [1.0, 5.0]]),
    )
    fields: dict[str, object] = {
        "scenario": "custom",
        "trial": 3,
        "goal_names": ("x", "y"),
        "time_s": np.array([0.0, 0.6, 1.25]),
        "observations": obs,
        "truth_sequence": (1, 0),
        "change_steps": (1,),
        "clicks": (Click(0, 1), Click(1, 0)),
        "source": "hand",
    }
    fields.update(overrides)
    return Trial(**fields)  # type: ignore[arg-type]


def test_round_trip_without_poses_and_term(tmp_path: Path) -> None:
    trial = _minimal()
    save_trials(tmp_path, [trial])
    back = load_trials(tmp_path).trials[0]
    _equal(trial, back)
    assert back.poses is None
    assert back.observations.term_deg is None
    assert np.isinf(back.observations.path_m[0, 1])


def test_tables_are_plain_csv(tmp_path: Path) -> None:
    save_trials(tmp_path, [_minimal()])
    with (tmp_path / "observations.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == OBSERVATIONS_HEADER
    assert [r["goal"] for r in rows[:2]] == ["1", "2"]  # goals are 1-based
    with (tmp_path / "trials.csv").open(newline="") as handle:
        row = next(csv.DictReader(handle))
    assert (row["goal_names"], row["truth"], row["change_steps"]) == ("x;y", "2>1", "1")
    events = (tmp_path / "events.csv").read_text().splitlines()
    assert events == [
        "scenario,trial,step,kind,goal",
        "custom,3,0,click,2",
        "custom,3,1,change,1",
        "custom,3,1,click,1",
    ]
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["format"] == "boir-trials"
    assert manifest["version"] == FORMAT_VERSION


def test_pandas_reads_the_tables(tmp_path: Path, simulated: list[Trial]) -> None:
    pd = pytest.importorskip("pandas")
    save_trials(tmp_path, simulated)
    obs = pd.read_csv(tmp_path / "observations.csv")
    assert len(obs) == sum(t.n_steps * t.n_goals for t in simulated)
    steps = pd.read_csv(tmp_path / "steps.csv")
    assert list(steps.columns) == ["scenario", "trial", "step", "t", "x", "y", "yaw"]


def _corrupt(folder: Path, name: str, old: str, new: str) -> None:
    path = folder / name
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize(
    ("name", "old", "new", "message"),
    [
        ("manifest.json", '"version": 2', '"version": 9', "version 9 is not supported.*newer"),
        ("manifest.json", '"boir-trials"', '"other"', "field format"),
        ("observations.csv", "custom,3,0,1,5.0", "custom,3,0,1,five", r"line 2, field angle_deg"),
        ("observations.csv", "custom,3,0,1,5.0", "custom,3,0,7,5.0", r"line 2, field goal"),
        ("steps.csv", "custom,3,1,0.6", "custom,4,1,0.6", "trial 4 is not listed"),
        ("trials.csv", ",2>1,", ",2>5,", "field truth"),
        ("events.csv", "custom,3,0,click", "custom,3,0,poke", "field kind"),
        ("events.csv", "custom,3,1,change,1", "custom,3,2,change,1", "disagree"),
        ("trials.csv", "scenario,trial,n_steps", "scenario,trial,steps", "lacks column 'n_steps'"),
    ],
)
def test_errors_name_file_line_and_field(
    tmp_path: Path, name: str, old: str, new: str, message: str
) -> None:
    save_trials(tmp_path, [_minimal()])
    _corrupt(tmp_path, name, old, new)
    with pytest.raises(TrialFileError, match=message) as info:
        load_trials(tmp_path)
    assert name in str(info.value)


def test_missing_files(tmp_path: Path) -> None:
    with pytest.raises(TrialFileError, match="not a trial folder"):
        load_trials(tmp_path / "nothing")
    with pytest.raises(TrialFileError, match=r"manifest\.json: missing"):
        load_trials(tmp_path)
    save_trials(tmp_path, [_minimal()])
    (tmp_path / "steps.csv").unlink()
    with pytest.raises(TrialFileError, match=r"steps\.csv: file missing"):
        load_trials(tmp_path)


def test_missing_observation_row(tmp_path: Path) -> None:
    save_trials(tmp_path, [_minimal()])
    lines = (tmp_path / "observations.csv").read_text().splitlines()
    (tmp_path / "observations.csv").write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(TrialFileError, match="no angle_deg for step 2, goal 2"):
        load_trials(tmp_path)


def test_duplicate_trials_refused(tmp_path: Path) -> None:
    with pytest.raises(TrialFileError, match="given twice"):
        save_trials(tmp_path, [_minimal(), _minimal()])


def test_goal_info_in_manifest(tmp_path: Path) -> None:
    goals = (Goal("x", 1.0, 2.0), Goal("y", 3.0, 4.0))
    save_trials(tmp_path, [_minimal()], {"custom": ScenarioInfo("custom", goals)})
    loaded = load_trials(tmp_path)
    assert loaded.scenarios["custom"].goals == goals
    assert loaded.map_grid("custom") is None
