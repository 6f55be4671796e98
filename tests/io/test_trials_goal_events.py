"""Trials whose goal set changes: validation, the trial format's version 2, runs and scores."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from boir.errors import DataError, TrialFileError, TruthError
from boir.filters.methods import make_recognizer, method_names
from boir.filters.recognizers import (
    BOIR,
    BOIRParams,
    run,
)
from boir.io.trials import load_trials, save_trials
from boir.scoring.evaluation import evaluate
from boir.scoring.metrics import score
from boir.trial import Click, GoalEvent, Observations, StepObservation, Trial, goal_presence

METHOD_NAMES = method_names()

NAN = math.nan


def _trial(**overrides: object) -> Trial:
    # Goals a, b from the start; c joins at step 2, a leaves at step 3. Truth a, then c.
    present = goal_presence(5, "abc", [GoalEvent(2, "added", 2), GoalEvent(3, "removed", 0)])
    angle = np.array([[10, 90, NAN], [5, 80, NAN], [40, 90, 30], [NAN, 100, 10], [NAN, 90, 5]])
    path = np.array([[4, 6, NAN], [3, 6, NAN], [3, 6, 4], [NAN, 6.5, 3], [NAN, 7, 2]])
    obs = Observations(
        angle_deg=angle,
        path_m=path,
        euclid_m=path,
        term_deg=np.where(present, 100.0, NAN),
        present=present,
    )
    args: dict[str, object] = {
        "scenario": "x",
        "trial": 1,
        "goal_names": ("a", "b", "c"),
        "time_s": np.arange(5) * 0.5,
        "observations": obs,
        "truth_sequence": (0, 2),
        "change_steps": (2,),
        "clicks": (Click(2, 2),),
        "goal_events": (GoalEvent(2, "added", 2), GoalEvent(3, "removed", 0)),
    }
    args.update(overrides)
    return Trial(**args)  # type: ignore[arg-type]


def test_presence_and_validation() -> None:
    trial = _trial()
    assert trial.present_per_step.tolist() == [
        [True, True, False],
        [True, True, False],
        [True, True, True],
        [False, True, True],
        [False, True, True],
    ]
    with pytest.raises(TruthError, match="not present at step 3"):
        _trial(truth_sequence=(0,), change_steps=())
    with pytest.raises(DataError, match="already present"):
        _trial(goal_events=(GoalEvent(2, "added", 2), GoalEvent(3, "added", 2)))
    with pytest.raises(DataError, match="does not match the goal events"):
        _trial(goal_events=(GoalEvent(2, "added", 2),))
    with pytest.raises(DataError, match="click"):
        _trial(clicks=(Click(1, 2),))
    with pytest.raises(DataError, match="NaN for a goal that is present"):
        Observations(
            angle_deg=np.array([[1.0, NAN]]),
            path_m=np.ones((1, 2)),
            euclid_m=np.ones((1, 2)),
            present=np.ones((1, 2), dtype=bool),
        )


def test_run_sees_only_the_goals_present() -> None:
    trial = _trial(clicks=())
    params = BOIRParams(switch_probability=0.2)
    trace = run(BOIR(params), trial)
    belief = np.exp(trace.log_belief)
    assert belief.sum(axis=1) == pytest.approx(np.ones(5), abs=1e-12)
    assert belief[0, 2] == 0.0
    assert belief[3, 0] == 0.0
    # By hand, the steps before c joins are BOIR on goals a, b alone.
    ref = BOIR(params)
    ref.reset(2)
    for t in range(2):
        expected = ref.step(
            StepObservation(
                angle_deg=trial.observations.angle_deg[t, :2],
                path_m=trial.observations.path_m[t, :2],
                euclid_m=trial.observations.euclid_m[t, :2],
            )
        )
        assert belief[t, :2] == pytest.approx(expected, abs=1e-12)
    # At step 2, c joins with 1/3 (a, b scaled by 2/3) before the step's filter update.
    ref.add_goal()
    third = ref.step(trial.observations.at(2))
    assert belief[2] == pytest.approx(third, abs=1e-12)


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_every_method_runs_and_scores_over_the_goals_present(method: str) -> None:
    trial = _trial()
    trace = run(make_recognizer(method), trial)
    s = score(trace, trial.truth_per_step, trial.scenario, trial.trial)
    assert 0.0 <= s.accuracy <= 100.0
    assert math.isfinite(s.logloss)
    result = evaluate([trial], methods=(method,))
    assert len(result.scores) == 1


def test_format_version_2_round_trip(tmp_path: Path) -> None:
    trial = _trial()
    save_trials(tmp_path, [trial])
    events = (tmp_path / "events.csv").read_text().splitlines()
    assert "x,1,2,goal_added,3" in events
    assert "x,1,3,goal_removed,1" in events
    assert events.index("x,1,2,goal_added,3") < events.index("x,1,2,change,3")
    rows = (tmp_path / "observations.csv").read_text().splitlines()
    assert len(rows) - 1 == int(trial.present_per_step.sum())  # only the goals present
    assert json.loads((tmp_path / "manifest.json").read_text())["version"] == 2
    back = load_trials(tmp_path).trials[0]
    assert back.goal_events == trial.goal_events
    np.testing.assert_array_equal(back.present_per_step, trial.present_per_step)
    mask = trial.present_per_step
    np.testing.assert_array_equal(back.observations.path_m[mask], trial.observations.path_m[mask])
    np.testing.assert_allclose(
        run(make_recognizer("BOIR"), back).log_belief,
        run(make_recognizer("BOIR"), trial).log_belief,
    )


def test_version_1_is_still_read_and_knows_no_goal_events(tmp_path: Path) -> None:
    fixed = _trial(
        goal_names=("a", "b"),
        observations=Observations(
            angle_deg=np.full((5, 2), 10.0), path_m=np.ones((5, 2)), euclid_m=np.ones((5, 2))
        ),
        truth_sequence=(0,),
        change_steps=(),
        clicks=(),
        goal_events=(),
    )
    save_trials(tmp_path, [fixed])
    manifest = tmp_path / "manifest.json"
    manifest.write_text(manifest.read_text().replace('"version": 2', '"version": 1'))
    back = load_trials(tmp_path).trials[0]
    assert back.goal_events == ()
    np.testing.assert_array_equal(back.observations.angle_deg, fixed.observations.angle_deg)
    with (tmp_path / "events.csv").open("a") as handle:
        handle.write("x,1,1,goal_removed,2\n")
    with pytest.raises(TrialFileError, match="version 1"):
        load_trials(tmp_path)


def test_an_observation_of_an_absent_goal_is_an_error(tmp_path: Path) -> None:
    save_trials(tmp_path, [_trial()])
    with (tmp_path / "observations.csv").open("a") as handle:
        handle.write("x,1,0,3,5.0,4.0,4.0,100.0\n")
    with pytest.raises(TrialFileError, match="not in the set"):
        load_trials(tmp_path)
