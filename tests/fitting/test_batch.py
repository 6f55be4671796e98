"""The batched engine equals the function forms, setting by setting and trial by trial."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boir.errors import DataError, ParameterError
from boir.filters.params import BOIRCTGParams, CTGParams
from boir.filters.recognizers import (
    AIRMParams,
    BOIRParams,
    boir_ctg_log_beliefs,
    boir_log_beliefs,
    ctg_log_beliefs,
    ecf_geometric_log_beliefs,
    ecf_log_beliefs,
    rbii1_log_beliefs,
)
from boir.fitting.batch import (
    BATCHED_METHODS,
    TrialBatch,
    batch_trials,
    earliness_from_correct,
    log_beliefs,
    score_settings,
)
from boir.scoring.metrics import earliness, logloss, score_trial, settle_segments
from boir.trial import Click, Observations, Trial


def make_trial(rng: np.random.Generator, n_goals: int, n_steps: int, trial: int = 1) -> Trial:
    obs = Observations(
        angle_deg=rng.uniform(0.0, 180.0, (n_steps, n_goals)),
        path_m=rng.uniform(0.0, 30.0, (n_steps, n_goals)),
        euclid_m=rng.uniform(0.0, 20.0, (n_steps, n_goals)),
        term_deg=rng.uniform(0.0, 180.0, (n_steps, n_goals)),
    )
    n_changes = int(rng.integers(0, min(3, n_steps)))
    changes = tuple(sorted(rng.choice(np.arange(1, n_steps), n_changes, replace=False).tolist()))
    truth = tuple(int(g) for g in rng.integers(0, n_goals, n_changes + 1))
    n_clicks = int(rng.integers(0, 3))
    click_steps = sorted(rng.integers(0, n_steps, n_clicks).tolist())
    clicks = tuple(Click(int(s), int(rng.integers(0, n_goals))) for s in click_steps)
    times = np.cumsum(rng.uniform(0.2, 1.0, n_steps))
    return Trial(
        "s", trial, tuple("abcdef"[:n_goals]), times - times[0], obs, truth, changes, clicks
    )


def random_setting(method: str, rng: np.random.Generator, n_goals: int) -> dict[str, float]:
    delta_choices = [0.0, 1.0, (n_goals - 1) / n_goals, float(rng.uniform(0, 1))]
    delta = float(rng.choice(delta_choices)) if rng.uniform() < 0.3 else float(rng.uniform())
    if method in ("BOIR", "BOIR-AIRM"):
        out = {
            "weight_angle": float(rng.uniform(0.01, 3.0)),
            "weight_path": float(rng.uniform(0.01, 3.0)),
            "angle_max_deg": float(rng.uniform(10.0, 360.0)),
            "path_max_m": float(rng.uniform(1.0, 50.0)),
            "switch_probability": delta,
        }
        if method == "BOIR-AIRM":
            lam = float(rng.uniform(0.05, 0.99))
            out |= {
                "activated_belief": lam,
                "threshold_belief": float(rng.uniform(0.01, lam)),
                "window_steps": float(rng.integers(1, 15)),
            }
        return out
    if method == "RBII-1":
        return {"rate_per_m": float(rng.uniform(0.01, 20.0)), "switch_probability": delta}
    if method == "CTG":
        return {"progress_rate_per_m": float(rng.uniform(0.01, 10.0)), "switch_probability": delta}
    if method == "BOIR-CTG":
        return {
            "weight_angle": float(rng.uniform(0.01, 3.0)),
            "weight_path": float(rng.uniform(0.01, 3.0)),
            "angle_max_deg": float(rng.uniform(10.0, 360.0)),
            "path_max_m": float(rng.uniform(1.0, 50.0)),
            "progress_rate_per_m": float(rng.uniform(0.01, 10.0)),
            "switch_probability": delta,
        }
    return {"heading_gain": float(rng.uniform(0.01, 50.0))}


def function_form(method: str, trial: Trial, s: dict[str, float]) -> np.ndarray:
    obs = trial.observations
    if method in ("BOIR", "BOIR-AIRM"):
        params = BOIRParams(
            **{
                k: s[k]
                for k in (
                    "weight_angle",
                    "weight_path",
                    "angle_max_deg",
                    "path_max_m",
                    "switch_probability",
                )
            }
        )
        airm = None
        if method == "BOIR-AIRM":
            window = (
                {"window_s": s["window_s"], "window_steps": None}
                if "window_s" in s
                else {"window_steps": int(s["window_steps"])}
            )
            airm = AIRMParams(
                activated_belief=s["activated_belief"],
                threshold_belief=s["threshold_belief"],
                **window,
            )
        return boir_log_beliefs(
            obs, trial.click_goal_per_step, params=params, airm=airm, time_s=trial.time_s
        )
    if method == "RBII-1":
        return rbii1_log_beliefs(
            obs, rate_per_m=s["rate_per_m"], switch_probability=s["switch_probability"]
        )
    if method == "CTG":
        return ctg_log_beliefs(obs, params=CTGParams(**s))
    if method == "BOIR-CTG":
        return boir_ctg_log_beliefs(obs, params=BOIRCTGParams(**s))
    if method == "ECF":
        return ecf_log_beliefs(obs, heading_gain=s["heading_gain"])
    return ecf_geometric_log_beliefs(obs, heading_gain=s["heading_gain"])


@pytest.mark.parametrize("method", list(BATCHED_METHODS))
@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_goals=st.integers(2, 5), seconds=st.booleans())
def test_batch_equals_function_form(method: str, seed: int, n_goals: int, seconds: bool) -> None:
    rng = np.random.default_rng(seed)
    trials = [make_trial(rng, n_goals, int(rng.integers(1, 25)), k) for k in range(3)]
    setting_list = [random_setting(method, rng, n_goals) for _ in range(4)]
    if method == "BOIR-AIRM" and seconds:
        for s in setting_list:
            s["window_s"] = float(rng.uniform(0.5, 8.0))
            del s["window_steps"]
    stacked = {k: [s[k] for s in setting_list] for k in setting_list[0]}
    batch = TrialBatch.from_trials(trials)
    lb = log_beliefs(method, batch, stacked)
    assert lb.shape == (4, 3, batch.n_steps, n_goals)
    for i, s in enumerate(setting_list):
        for b, trial in enumerate(trials):
            expected = function_form(method, trial, s)
            got = lb[i, b, : trial.n_steps]
            assert np.array_equal(np.isneginf(got), np.isneginf(expected))
            finite = np.isfinite(expected)
            np.testing.assert_allclose(got[finite], expected[finite], rtol=0, atol=1e-12)
    # Scores equal those of boir.scoring.metrics on the function form.
    scores = score_settings(method, batch, stacked, chunk_size=3)
    for i, s in enumerate(setting_list):
        for b, trial in enumerate(trials):
            want = score_trial(
                "s", b, method, function_form(method, trial, s), trial.truth_per_step
            )
            assert scores.accuracy[i, b] == pytest.approx(want.accuracy, abs=1e-9)
            assert scores.logloss[i, b] == pytest.approx(want.logloss, rel=1e-12, abs=1e-12)
            estimate = np.argmax(function_form(method, trial, s), axis=1)
            segments = settle_segments(estimate, trial.truth_per_step, trial.time_s)
            assert scores.earliness[i, b] == pytest.approx(earliness(segments), abs=1e-12)


def test_unreachable_goal_gives_minus_inf_and_dead_steps_keep_the_belief() -> None:
    obs = Observations(
        angle_deg=np.array([[10.0, 20.0], [10.0, 20.0], [5.0, 5.0]]),
        path_m=np.array([[1.0, math.inf], [math.inf, math.inf], [2.0, 2.0]]),
        euclid_m=np.ones((3, 2)),
    )
    trial = Trial("s", 1, ("a", "b"), np.arange(3.0), obs, (0,))
    lb = log_beliefs("BOIR", TrialBatch.from_trials([trial]))[0, 0]
    expected = boir_log_beliefs(obs)
    assert np.isneginf(lb[0, 1])
    assert np.isneginf(expected[0, 1])
    np.testing.assert_array_equal(lb[1], lb[0])  # no evidence at step 1: belief kept
    np.testing.assert_allclose(lb[2], expected[2], atol=1e-12)


def test_hand_computed_two_steps() -> None:
    # One goal pair, Δ = 0.2: prior uniform, L = exp(-a/180/0.6 - p/25/0.4).
    obs = Observations(
        angle_deg=np.array([[0.0, 180.0]]), path_m=np.array([[0.0, 0.0]]), euclid_m=np.ones((1, 2))
    )
    trial = Trial("s", 1, ("a", "b"), np.zeros(1), obs, (0,))
    lb = log_beliefs("BOIR", TrialBatch.from_trials([trial]))[0, 0, 0]
    w = math.exp(-1.0 / 0.6)
    assert math.exp(lb[0]) == pytest.approx(1.0 / (1.0 + w), abs=1e-15)
    scores = score_settings("BOIR", TrialBatch.from_trials([trial]))
    assert scores.logloss[0, 0] == pytest.approx(math.log10(1.0 + w), abs=1e-15)
    assert scores.logloss[0, 0] == pytest.approx(logloss(lb[None], [0]), abs=1e-15)


def test_earliness_hand_computed() -> None:
    # Segments [0, 3) and [3, 5); times 0, 1, 2, 3, 5 (median period 1).
    obs = Observations(
        angle_deg=np.zeros((5, 2)), path_m=np.zeros((5, 2)), euclid_m=np.zeros((5, 2))
    )
    trial = Trial("s", 1, ("a", "b"), np.array([0.0, 1.0, 2.0, 3.0, 5.0]), obs, (0, 1), (3,))
    batch = TrialBatch.from_trials([trial])
    correct = np.array(
        [
            [[False, True, True, False, True]],  # settles at 1 (1/3), at 4 (2/3)
            [[True, True, False, True, False]],
        ]
    )  # never settles: 1 and 1
    out = earliness_from_correct(correct, batch)
    assert out[0, 0] == pytest.approx((1 / 3 + (5 - 3) / (6 - 3)) / 2)
    assert out[1, 0] == pytest.approx(1.0)


def test_batches_group_by_goal_count_and_bad_settings_are_parameter_errors() -> None:
    rng = np.random.default_rng(0)
    trials = [make_trial(rng, 3, 5, 1), make_trial(rng, 4, 6, 2), make_trial(rng, 3, 7, 3)]
    groups = batch_trials(trials)
    assert [idx for idx, _ in groups] == [[0, 2], [1]]
    with pytest.raises(DataError, match="one goal count"):
        TrialBatch.from_trials(trials)
    batch = groups[0][1]
    with pytest.raises(ParameterError, match="switch_probability"):
        log_beliefs("BOIR", batch, {"switch_probability": 1.5})
    with pytest.raises(ParameterError, match="unknown parameter 'rate'"):
        log_beliefs("BOIR", batch, {"rate": 1.0})
    with pytest.raises(ParameterError, match="unknown method"):
        log_beliefs("Kalman", batch)
    with pytest.raises(ParameterError, match="differ in length"):
        log_beliefs("BOIR", batch, {"weight_angle": [1, 2], "weight_path": [1, 2, 3]})


def test_ties_go_to_the_lowest_goal_index_as_in_accuracy() -> None:
    obs = Observations(
        angle_deg=np.array([[30.0, 30.0, 90.0]] * 4),
        path_m=np.array([[5.0, 5.0, 9.0]] * 4),
        euclid_m=np.ones((4, 3)),
    )
    first = Trial("s", 1, ("a", "b", "c"), np.arange(4.0), obs, (0,))
    second = Trial("s", 2, ("a", "b", "c"), np.arange(4.0), obs, (1,))
    scores = score_settings("BOIR", TrialBatch.from_trials([first, second]))
    assert scores.accuracy[0].tolist() == [100.0, 0.0]
    assert (
        scores.accuracy[0, 1]
        == score_trial("s", 2, "BOIR", boir_log_beliefs(obs), second.truth_per_step).accuracy
    )


def test_driven_by_the_registry() -> None:
    from boir.filters.methods import get_method, method_names, registered
    from boir.fitting.batch import batched_methods, default_settings
    from boir.fitting.plan import fit
    from tests.builders import NEAREST

    assert batched_methods() == method_names()
    for name in method_names():
        expected = {
            k: v for k, v in get_method(name).params_type().to_dict().items() if v is not None
        }
        assert default_settings(name) == expected
    # Every method at the registry's defaults equals its registered function form.
    rng = np.random.default_rng(3)
    trials = [make_trial(rng, 3, 12, k) for k in range(3)]
    batch = TrialBatch.from_trials(trials)
    for name in method_names():
        method = get_method(name)
        lb = log_beliefs(name, batch)
        for b, trial in enumerate(trials):
            want = method.log_beliefs(trial, method.params())
            np.testing.assert_allclose(lb[0, b, : trial.n_steps], want, rtol=0, atol=1e-12)
    # Ranges are the registry's.
    with pytest.raises(ParameterError, match=r"RBII-1.rate_per_m: expected a number in \(0.0"):
        log_beliefs("RBII-1", batch, {"rate_per_m": 0.0})
    # A method without a batched kernel runs through its function form, setting by setting.
    with registered(NEAREST):
        assert "Nearest" not in batched_methods()
        lb = log_beliefs("Nearest", batch, {"length_scale_m": [1.0, 3.0]})
        for s, scale in enumerate((1.0, 3.0)):
            for b, trial in enumerate(trials):
                want = NEAREST.log_beliefs(trial, NEAREST.params({"length_scale_m": scale}))
                np.testing.assert_array_equal(lb[s, b, : trial.n_steps], want)
        with pytest.raises(ParameterError, match=r"Nearest\.length_scale_m: expected a number"):
            log_beliefs("Nearest", batch, {"length_scale_m": -1.0})
        [fitted] = fit(trials, ["Nearest"], starts=1)
        assert list(fitted.values) == ["length_scale_m"]
        assert fitted.objective <= fitted.default_objective
