"""Offline equals live: ``boir recognize`` on a bag and ``bag2trial`` + ``evaluate`` agree.

The same bag, the same method and the same (default) parameters give the same beliefs to 1e-9
whichever way they are computed — the window of AIRM included (it is 10 s on both sides).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from boir.cli.main import main
from boir.filters.methods import method_names
from boir.io.goals import GoalSet, write_goals
from boir.io.trials import load_trials
from boir.scoring.evaluation import evaluate
from boir.scoring.metrics import accuracy
from tests.builders import BAG_GOALS, N_POSES, recognize_live, standard_messages, write_bag


@pytest.mark.parametrize("method", ["BOIR-AIRM", "BOIR", "RBII-1", "ECF", "ECF-geometric"])
def test_recognize_and_bag2trial_evaluate_give_the_same_beliefs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, method: str
) -> None:
    assert method in method_names()
    goals = write_goals(GoalSet(BAG_GOALS), tmp_path / "goals.yaml")
    bag = write_bag(tmp_path / "run", "ros1", standard_messages())

    # What recognize computes, in float64, before the bag stores it as float32.
    out_bag = tmp_path / "out.bag"
    argv = ["recognize", str(bag), "--goals", str(goals), "--out", str(out_bag)]
    live = recognize_live(monkeypatch, [*argv, "--methods", method])

    folder = tmp_path / "trial"
    argv = ["bag2trial", str(bag), "--goals", str(goals), "--out", str(folder), "--truth", "a>b>c"]
    assert main(argv) == 0
    [trial] = load_trials(folder).trials
    result = evaluate([trial], (method,))
    offline = result.traces[(trial.scenario, trial.trial, method)].belief

    assert live["probabilities"].shape == offline.shape == (N_POSES, len(BAG_GOALS))
    np.testing.assert_allclose(live["probabilities"], offline, rtol=0, atol=1e-9)
    # Hence the same score: the accuracy of the live beliefs is evaluate's.
    [score] = result.scores
    live_accuracy = accuracy(np.argmax(live["probabilities"], axis=1), trial.truth_per_step)
    assert live_accuracy == pytest.approx(score.accuracy, abs=1e-12)
