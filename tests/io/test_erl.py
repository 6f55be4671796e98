"""Reader of the published recordings, on small recordings written by the tests."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from boir.errors import RecordingError, TruthError
from boir.io.erl import (
    PUBLISHED_TRUTH,
    discover,
    parse_truth_sequence,
    read_recordings,
    read_truth_csv,
    read_value_file,
)
from tests.builders import make_trial_files, toy_observations, write_value_file


def test_reads_trials_events_and_truth(recordings: Callable[..., Path]) -> None:
    root = recordings(n_trials=2, n_steps=12)
    trials = read_recordings(root)
    assert [(t.scenario, t.trial) for t in trials] == [("1", 1), ("1", 2), ("3", 1), ("3", 2)]
    s1, s3 = trials[0], trials[2]
    assert s1.n_steps == 12
    assert s1.n_goals == 3
    assert s1.change_steps == (5,)
    assert s1.clicks == ()
    # S1 truth 2>1: goal index 1 until the change step, which counts for the new goal 0.
    assert s1.truth_per_step.tolist() == [1] * 5 + [0] * 7
    # S3: the k-th click selects the k-th truth goal (1>2>3).
    assert [(c.step, c.goal) for c in s3.clicks] == [(0, 0), (4, 1), (8, 2)]
    assert s1.time_s[1] == pytest.approx(0.6)
    expected = toy_observations(12, 3, seed=101)
    np.testing.assert_allclose(s1.observations.angle_deg, expected["angle_deg"])
    assert s1.observations.term_deg is not None


def test_subsets_and_single_scenario_folder(recordings: Callable[..., Path]) -> None:
    root = recordings(n_trials=3)
    assert discover(root) == {"1": [1, 2, 3], "3": [1, 2, 3]}
    chosen = read_recordings(root, scenarios=["3"], trials=[2])
    assert [(t.scenario, t.trial) for t in chosen] == [("3", 2)]
    assert len(read_recordings(root / "data1")) == 3
    with pytest.raises(RecordingError, match="no folder data2"):
        read_recordings(root, scenarios=["2"])


def test_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="folder not found"):
        read_recordings(tmp_path / "nope")
    with pytest.raises(RecordingError, match="no scenario folders"):
        read_recordings(tmp_path)


def test_missing_file_is_named(recordings: Callable[..., Path]) -> None:
    root = recordings()
    victim = root / "data1" / "term" / "term2_01.text"
    victim.unlink()
    with pytest.raises(RecordingError, match=r"term2_01\.text: file not found"):
        read_recordings(root)


def test_unequal_row_counts(recordings: Callable[..., Path]) -> None:
    root = recordings()
    victim = root / "data1" / "euclidean" / "dis3_02.text"
    lines = victim.read_text().splitlines()
    victim.write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(
        RecordingError,
        match=r"dis3_02\.text: 11 rows, but .*angle1_02\.text "
        "has 12",
    ):
        read_recordings(root)


def test_non_numeric_value_names_file_and_line(recordings: Callable[..., Path]) -> None:
    root = recordings()
    victim = root / "data3" / "angle" / "angle1_01.text"
    lines = victim.read_text().splitlines()
    lines[3] = "10001200000000,abc"
    victim.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError, match=r"angle1_01\.text, line 4: .*'10001200000000,abc'"):
        read_recordings(root)


def test_non_finite_value(tmp_path: Path) -> None:
    path = tmp_path / "x.text"
    write_value_file(path, [1, 2], [1.0, float("nan")])
    with pytest.raises(RecordingError, match="line 3"):
        read_value_file(path)
    path.write_text("\n")
    with pytest.raises(RecordingError, match="no 'ROS_time_ns,value' rows"):
        read_value_file(path)


def test_change_time_not_in_path1(recordings: Callable[..., Path]) -> None:
    root = recordings()
    write_value_file(root / "data1" / "change" / "change_01.text", [123], [1])
    with pytest.raises(
        RecordingError,
        match=r"change_01\.text: event time 123 matches 0 "
        r"timestamps of .*path1_01\.text",
    ):
        read_recordings(root)


def test_truth_naming_a_goal_the_scenario_lacks(
    recordings: Callable[..., Path], tmp_path: Path
) -> None:
    root = recordings()
    csv = tmp_path / "truth.csv"
    csv.write_text("scenario,trial,goals\n1,1,2>4\n1,2,2>1\n3,1,1>2>3\n3,2,1>2>3\n")
    with pytest.raises(TruthError, match=r"names goal 4, but the scenario has goals 1\.\.3"):
        read_recordings(root, truth=read_truth_csv(csv))


def test_fewer_truth_goals_than_changes(recordings: Callable[..., Path], tmp_path: Path) -> None:
    root = recordings()
    csv = tmp_path / "truth.csv"
    csv.write_text("scenario,trial,goals,source\n1,1,2>1,x\n1,2,2>1,x\n3,1,1>2,x\n3,2,1>2>3,x\n")
    with pytest.raises(TruthError, match="has 2 goals, but the recording has 2 changes"):
        read_recordings(root, truth=read_truth_csv(csv))


def test_trial_without_truth(recordings: Callable[..., Path]) -> None:
    root = recordings()
    with pytest.raises(TruthError, match="no ground truth for scenario 1 trial 1"):
        read_recordings(root, truth={})


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("scenario,trial\n1,1\n", "no column 'goals' in the header scenario,trial"),
        ("scenario,trial,goals\n1,1,\n", "line 2: missing field 'goals'"),
        ("", "empty file"),
        ("scenario,trial,goals\n", "no rows after the header"),
        ("scenario,trial,goals\n1,1,b>a\n", "1-based goal numbers"),
        ("scenario,trial,goals\n1,1,2>1\n1,1,2>1\n", "appears twice"),
        (None, "file not found"),
    ],
)
def test_truth_csv_errors(tmp_path: Path, text: str | None, message: str) -> None:
    csv = tmp_path / "t.csv"
    if text is not None:
        csv.write_text(text)
    with pytest.raises(TruthError, match=message):
        read_truth_csv(csv)


def test_parse_truth_sequence() -> None:
    assert parse_truth_sequence(" 1>2>3 ", where="x") == (1, 2, 3)
    with pytest.raises(TruthError, match="start at 1"):
        parse_truth_sequence("0>1", where="x")


def test_published_truth_table() -> None:
    assert len(PUBLISHED_TRUTH) == 80
    assert PUBLISHED_TRUTH[("1", 7)] == (2, 1)
    assert PUBLISHED_TRUTH[("2", 20)] == (3,)
    assert PUBLISHED_TRUTH[("3", 1)] == (1, 2, 3)
    assert PUBLISHED_TRUTH[("4", 20)] == (5, 1)


def test_two_goal_scenario_without_events(tmp_path: Path) -> None:
    obs = toy_observations(4, 2, seed=3)
    make_trial_files(tmp_path / "data2", 1, obs)
    (trial,) = read_recordings(tmp_path / "data2", truth={("2", 1): (2,)})
    assert trial.truth_per_step.tolist() == [1, 1, 1, 1]


def test_more_truth_goals_than_changes_is_an_error(
    recordings: Callable[..., Path], tmp_path: Path
) -> None:
    root = recordings()
    csv = tmp_path / "truth.csv"
    csv.write_text("scenario,trial,goals\n1,1,2>1>3\n1,2,2>1\n3,1,1>2>3\n3,2,1>2>3\n")
    with pytest.raises(
        TruthError,
        match=r"has 3 goals, but the recording has 1 changes in .*"
        r"change_01\.text; expected 2 truth goals",
    ):
        read_recordings(root, truth=read_truth_csv(csv))


def test_missing_change_file_is_named(recordings: Callable[..., Path]) -> None:
    root = recordings()
    (root / "data1" / "change" / "change_01.text").unlink()
    with pytest.raises(TruthError, match=r"no change file \(.*change_01\.text is missing\)"):
        read_recordings(root)


@pytest.mark.parametrize(
    ("folder", "name", "value", "message"),
    [
        (
            "path",
            "path2_01.text",
            "-1.5",
            r"path2_01\.text, row 3 \(time \d+\): path length \(m\) "
            r"-1\.5 is outside 0\.\.inf",
        ),
        (
            "angle",
            "angle3_01.text",
            "200.0",
            r"angle3_01\.text, row 3 .*angle \(degrees\) "
            r"200\.0 is outside 0\.\.180",
        ),
        ("euclidean", "dis1_01.text", "-0.1", r"dis1_01\.text, row 3 .*distance"),
    ],
)
def test_values_out_of_range_name_file_and_row(
    recordings: Callable[..., Path], folder: str, name: str, value: str, message: str
) -> None:
    root = recordings()
    victim = root / "data1" / folder / name
    lines = victim.read_text().splitlines()
    stamp = lines[3].split(",")[0]
    lines[3] = f"{stamp},{value}"
    victim.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError, match=message):
        read_recordings(root)
