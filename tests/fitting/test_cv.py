"""Cross-validation: folds, held-out scores, per-scenario fits, profiles and in-sample rows."""

from __future__ import annotations

import numpy as np
import pytest

from boir.errors import DataError, ParameterError
from boir.fitting.batch import TrialBatch, score_settings
from boir.fitting.cv import cross_validate, group_folds, kfold_folds, objective_profile
from boir.fitting.plan import Fold, fit
from tests.builders import simulate_boir_trials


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
