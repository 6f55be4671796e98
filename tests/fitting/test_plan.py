"""The parameter fit: recovery of known parameters, determinism, seeded starts, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import ParameterError
from boir.filters.recognizers import BOIRParams, boir_log_beliefs
from boir.fitting.objective import FitProblem
from boir.fitting.plan import fit, plan_fit, start_points
from boir.fitting.space import fit_space
from boir.scoring.metrics import logloss
from boir.trial import Click, Trial
from tests.builders import simulate_boir_trials


def test_synthetic_recovery() -> None:
    truth = {"angle_rate": 0.02, "path_rate": 0.15, "switch_probability": 0.1}
    trials = simulate_boir_trials(0.02, 0.15, 0.1, n_trials=40, n_steps=60, seed=1)
    [result] = fit(trials, ["BOIR"], starts=3, seed=0)
    for name, value in truth.items():
        assert result.values[name] == pytest.approx(value, rel=0.1), name
    assert result.bounds_hit == ()
    assert result.objective < result.default_objective
    assert all(s.converged for s in result.starts)
    # The objective is the log-loss of boir.scoring.metrics, pooled over steps, at the fitted
    # params.
    params = BOIRParams(**result.params)
    per_step = [
        logloss(boir_log_beliefs(t.observations, params=params), t.truth_per_step) * t.n_steps
        for t in trials
    ]
    assert result.objective == pytest.approx(
        sum(per_step) / sum(t.n_steps for t in trials), rel=1e-10
    )
    # Paper's terms: the weights that give the rates with maxima 180° and 25 m.
    assert result.params["weight_angle"] == pytest.approx(1 / (180 * result.values["angle_rate"]))
    assert result.params["path_max_m"] == 25.0


def test_fit_is_deterministic_and_trial_weighting_differs() -> None:
    trials = simulate_boir_trials(0.03, 0.1, 0.2, n_trials=6, n_steps=20, seed=2)
    trials += simulate_boir_trials(0.03, 0.1, 0.2, n_trials=2, n_steps=80, seed=3)
    a = fit(trials, ["BOIR"], starts=2, seed=5)
    b = fit(trials, ["BOIR"], starts=2, seed=5)
    assert a == b
    c = fit(trials, ["BOIR"], starts=2, seed=5, weighting="trial")
    problem = FitProblem("BOIR", trials, "trial")
    direct = np.mean(
        [
            logloss(
                boir_log_beliefs(t.observations, params=BOIRParams(**c[0].params)), t.truth_per_step
            )
            for t in trials
        ]
    )
    assert c[0].objective == pytest.approx(direct, rel=1e-10)
    assert problem.weighting == "trial"
    assert c[0].values != a[0].values


def test_start_points_are_seeded_and_in_the_box() -> None:
    space = fit_space("BOIR", n_goals=3)
    a, b = start_points(space, 5, 7), start_points(space, 5, 7)
    assert a == b
    assert a[0] == pytest.approx(tuple(math.log(v) for v in space.defaults.values()))
    for point in a:
        for z, (lo, hi) in zip(point, space.log_bounds, strict=True):
            assert lo <= z <= hi
    assert start_points(space, 5, 8)[1:] != a[1:]
    with pytest.raises(ParameterError, match="starts"):
        start_points(space, 0, 1)


def _clicked(trials: list[Trial]) -> list[Trial]:
    return [
        Trial(
            t.scenario,
            t.trial,
            t.goal_names,
            t.time_s,
            t.observations,
            t.truth_sequence,
            t.change_steps,
            (Click(0, t.truth_sequence[0]),),
        )
        for t in trials
    ]


def test_refuses_click_methods_on_clicks_taken_from_the_truth() -> None:
    trials = _clicked(simulate_boir_trials(0.03, 0.1, 0.2, n_trials=3, n_steps=15, seed=7))
    with pytest.raises(ParameterError, match="truth label"):
        fit(trials, ["BOIR-AIRM"], clicks_from_truth=True)
    with pytest.raises(ParameterError, match="truth label"):
        plan_fit(trials, ["BOIR", "BOIR-AIRM"], clicks_from_truth=True)
    # Independent clicks: BOIR-AIRM is fitted.
    [result] = fit(trials, ["BOIR-AIRM"], starts=1)
    assert set(result.values) == {
        "angle_rate",
        "path_rate",
        "switch_probability",
        "activated_belief",
        "threshold_fraction",
    }
    assert result.params["threshold_belief"] <= result.params["activated_belief"]
    no_clicks = simulate_boir_trials(0.03, 0.1, 0.2, n_trials=2, n_steps=10, seed=8)
    with pytest.raises(ParameterError, match="clicks"):
        fit(no_clicks, ["BOIR-AIRM"])


def test_by_scenario_skips_click_methods_where_a_scenario_has_no_clicks() -> None:
    with_clicks = _clicked(
        simulate_boir_trials(0.03, 0.1, 0.2, n_trials=3, n_steps=15, seed=13, scenario="c")
    )
    without = simulate_boir_trials(0.03, 0.1, 0.2, n_trials=3, n_steps=15, seed=14, scenario="n")
    fits = fit(with_clicks + without, ["BOIR", "BOIR-AIRM"], by_scenario=True, starts=1)
    assert [(f.scenario, f.method) for f in fits] == [
        ("c", "BOIR"),
        ("c", "BOIR-AIRM"),
        ("n", "BOIR"),
    ]
