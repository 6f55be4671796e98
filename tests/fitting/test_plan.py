"""The parameter fit: recovery of known parameters, bounds, folds, refusal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import DataError, ParameterError
from boir.filters.recognizers import BOIRParams, boir_log_beliefs
from boir.fitting.batch import TrialBatch, score_settings
from boir.fitting.cv import cross_validate, group_folds, kfold_folds, objective_profile
from boir.fitting.objective import FitProblem
from boir.fitting.plan import Fold, fit, plan_fit, start_points
from boir.fitting.space import fit_space
from boir.fitting.sweep import sweep_settings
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


def test_switch_probability_bounded_by_the_memoryless_point_and_flagged() -> None:
    # Goals that change at nearly every step: the best Δ in the box is its top, (N-1)/N.
    trials = simulate_boir_trials(0.03, 0.1, 0.95, n_trials=10, n_steps=40, n_goals=4, seed=4)
    [result] = fit(trials, ["BOIR"], starts=2)
    assert result.bounds["switch_probability"][1] == pytest.approx(0.75)
    assert result.values["switch_probability"] <= 0.75 + 1e-12
    assert "switch_probability" in result.bounds_hit
    space = fit_space("BOIR", n_goals=5)
    assert space.parameters[2].high == pytest.approx(0.8)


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


def test_gradient_matches_a_finer_difference() -> None:
    trials = simulate_boir_trials(0.03, 0.1, 0.2, n_trials=3, n_steps=30, seed=6)
    problem = FitProblem("BOIR", trials)
    z = np.log([0.02, 0.2, 0.3])
    _, grad = problem.value_and_gradient(z)
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1e-4
        fd = (problem.objective_log(z + e)[0] - problem.objective_log(z - e)[0]) / 2e-4
        assert grad[i] == pytest.approx(fd, rel=1e-4)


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


def test_folds() -> None:
    trials = simulate_boir_trials(0.03, 0.1, 0.2, n_trials=7, n_steps=5, seed=9)
    folds = kfold_folds(trials, 3, seed=1)
    held = sorted(i for f in folds for i in f.held_out)
    assert held == list(range(7))
    assert kfold_folds(trials, 3, seed=1) == folds
    with pytest.raises(ParameterError, match="fold count"):
        kfold_folds(trials, 1)
    groups = {("syn", k): "early" if k <= 3 else "late" for k in range(1, 8)}
    g = group_folds(trials, groups)
    assert [(f.name, f.held_out) for f in g] == [("early", (0, 1, 2)), ("late", (3, 4, 5, 6))]
    with pytest.raises(DataError, match="trial 7"):
        group_folds(trials, {k: v for k, v in groups.items() if k[1] != 7})
    with pytest.raises(DataError, match="at least 2 groups"):
        group_folds(trials, dict.fromkeys(groups, "one"))


def test_cross_validation_scores_held_out_trials_only() -> None:
    trials = simulate_boir_trials(0.04, 0.2, 0.1, n_trials=8, n_steps=30, seed=10)
    folds = [Fold("a", (0, 1, 2, 3)), Fold("b", (4, 5, 6, 7))]
    fits = fit(trials, ["BOIR"], folds=folds, starts=2)
    assert [f.fold for f in fits] == ["all", "a", "b"]
    assert fits[1].n_trials == 4
    rows = cross_validate(trials, fits, folds)
    assert [(r.fold, r.variant) for r in rows] == [
        ("a", "BOIR"),
        ("a", "BOIR-fit"),
        ("b", "BOIR"),
        ("b", "BOIR-fit"),
    ]
    # The held-out score of fold a's fitted row is the fit of fold a on trials 0-3.
    batch = TrialBatch.from_trials(trials[:4])
    want = score_settings("BOIR", batch, fits[1].params)
    assert rows[1].logloss == pytest.approx(float(want.logloss.mean()), rel=1e-12)
    assert rows[1].earliness == pytest.approx(float(want.earliness.mean()), rel=1e-12)
    assert all(r.logloss < d.logloss for d, r in zip(rows[::2], rows[1::2], strict=True))


def test_by_scenario_fits_one_set_per_scenario_and_profile() -> None:
    trials = simulate_boir_trials(0.02, 0.1, 0.1, n_trials=4, n_steps=30, seed=11, scenario="x")
    trials += simulate_boir_trials(0.08, 0.1, 0.1, n_trials=4, n_steps=30, seed=12, scenario="y")
    fits = fit(trials, ["BOIR"], by_scenario=True, starts=2)
    assert [(f.scenario, f.n_trials) for f in fits] == [("x", 4), ("y", 4)]
    assert fits[0].values["angle_rate"] < fits[1].values["angle_rate"]
    grid, values = objective_profile(trials[:4], fits[0])
    assert values.min() >= fits[0].objective - 1e-9
    assert grid[-1] == pytest.approx(2 / 3)


def test_sweep_settings_grid() -> None:
    points, settings = sweep_settings(
        "BOIR", {"angle_rate": [0.01, 0.02], "switch_probability": [0.1, 0.2, 0.3]}, n_goals=3
    )
    assert len(points) == 6
    assert points[1] == {"angle_rate": 0.01, "switch_probability": 0.2}
    assert settings["weight_angle"][0] == pytest.approx(1 / (180 * 0.01))
    with pytest.raises(ParameterError, match="BOIR: unknown parameter 'speed'"):
        sweep_settings("BOIR", {"speed": [1.0]}, n_goals=3)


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


def test_in_sample_figures_are_those_of_evaluate_with_the_fitted_parameters() -> None:
    from boir.fitting.cv import in_sample_rows
    from boir.scoring.evaluation import MethodConfig, evaluate

    trials = simulate_boir_trials(0.02, 0.1, 0.1, n_trials=4, n_steps=30, seed=15, scenario="x")
    trials += simulate_boir_trials(0.06, 0.2, 0.2, n_trials=3, n_steps=25, seed=16, scenario="y")
    fits = fit(trials, ["BOIR"], by_scenario=True, starts=2)
    rows = {(r.scenario, r.variant): r for r in in_sample_rows(trials, fits)}
    config = MethodConfig(per_scenario={f.scenario: {"BOIR": f.params} for f in fits})
    scores = evaluate(trials, ["BOIR"], config=config).scores
    default_scores = evaluate(trials, ["BOIR"]).scores
    for scenario in ("x", "y"):
        mine = [s for s in scores if s.scenario == scenario]
        assert rows[(scenario, "BOIR-fit")].logloss == pytest.approx(
            float(np.mean([s.logloss for s in mine])), rel=1e-12
        )
        assert rows[(scenario, "BOIR-fit")].accuracy == pytest.approx(
            float(np.mean([s.accuracy for s in mine])), rel=1e-12
        )
        base = [s for s in default_scores if s.scenario == scenario]
        assert rows[(scenario, "BOIR")].logloss == pytest.approx(
            float(np.mean([s.logloss for s in base])), rel=1e-12
        )
    # The step-weighted objective is the fit's own training log-loss.
    for f in fits:
        mine = [s for s in scores if s.scenario == f.scenario]
        pooled = sum(s.logloss * s.n_steps for s in mine) / sum(s.n_steps for s in mine)
        assert f.objective == pytest.approx(pooled, rel=1e-12)
