"""Recognisers: class form against function form, hand-computed steps, the registry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import DataError, ParameterError
from boir.filters.methods import make_recognizer, method_names
from boir.filters.recognizers import (
    BOIR,
    ECF,
    PAPER_AIRM,
    RBII1,
    AIRMParams,
    BOIRParams,
    ECFGeometric,
    Recognizer,
    boir_log_beliefs,
    ecf_geometric_log_beliefs,
    ecf_log_beliefs,
    rbii1_log_beliefs,
    run,
)
from boir.trial import Click, Observations, StepObservation, Trial
from tests.builders import toy_observations


def _trial(
    n_steps: int = 30, n_goals: int = 3, clicks: tuple[Click, ...] = (), seed: int = 1
) -> Trial:
    obs = Observations(**toy_observations(n_steps, n_goals, seed))
    return Trial(
        "9",
        1,
        tuple("abcdefg"[:n_goals]),
        np.arange(n_steps, dtype=np.float64) * 0.6,
        obs,
        truth_sequence=(0, 1),
        change_steps=(n_steps // 2,),
        clicks=clicks,
    )


@pytest.mark.parametrize("n_goals", [2, 3, 5])
def test_class_form_and_function_form_agree(n_goals: int) -> None:
    trial = _trial(n_goals=n_goals, clicks=(Click(0, 0), Click(12, 1), Click(15, 1)))
    obs, clicks = trial.observations, trial.click_goal_per_step
    pairs = {
        "BOIR": boir_log_beliefs(obs),
        "BOIR-AIRM": boir_log_beliefs(obs, clicks, airm=PAPER_AIRM),
        "RBII-1": rbii1_log_beliefs(obs, rate_per_m=5.5),
        "ECF": ecf_log_beliefs(obs),
        "ECF-geometric": ecf_geometric_log_beliefs(obs),
    }
    for name, expected in pairs.items():
        # The paper's AIRM (10 steps) on both sides; the registry's default window is 10 s.
        rec = make_recognizer(name, airm=PAPER_AIRM) if name == "BOIR-AIRM" else None
        trace = run(rec or make_recognizer(name), trial)
        assert trace.method == name
        np.testing.assert_allclose(trace.log_belief, expected, rtol=1e-12, atol=1e-12)


def test_function_form_with_window_in_seconds_matches_class() -> None:
    trial = _trial(clicks=(Click(3, 2),))
    airm = AIRMParams(window_steps=None, window_s=4.0)
    expected = boir_log_beliefs(
        trial.observations, trial.click_goal_per_step, airm=airm, time_s=trial.time_s
    )
    np.testing.assert_allclose(run(BOIR(airm=airm), trial).log_belief, expected, atol=1e-12)


def test_boir_airm_first_step_by_hand() -> None:
    # 2 goals, click on goal 1 at step 0: prior := [0.05, 0.95]; predicted = prior @ M
    # = [0.8*0.05 + 0.2*0.95, 0.2*0.05 + 0.8*0.95] = [0.23, 0.77]; times a_0 = [0.05, 0.95];
    # times the likelihood.
    obs = StepObservation(
        angle_deg=np.array([0.0, 90.0]),
        path_m=np.array([5.0, 10.0]),
        euclid_m=np.array([5.0, 10.0]),
    )
    rec = BOIR(airm=PAPER_AIRM)
    rec.reset(2)
    got = rec.step(obs, click=1)
    lik = np.array([math.exp(-0.5), math.exp(-(0.5 / 0.6) - 1.0)])
    joint = np.array([0.23, 0.77]) * np.array([0.05, 0.95]) * lik
    assert got == pytest.approx(joint / joint.sum())
    # next step: a_1 = [1 - (0.95 - 0.06), 0.95 - 0.06] = [0.11, 0.89]
    prior = joint / joint.sum()
    predicted = np.array([0.8 * prior[0] + 0.2 * prior[1], 0.2 * prior[0] + 0.8 * prior[1]])
    joint2 = predicted * np.array([0.11, 0.89]) * lik
    assert rec.step(obs) == pytest.approx(joint2 / joint2.sum())


def test_newer_click_replaces_older() -> None:
    trial = _trial(clicks=(Click(0, 0), Click(5, 2)))
    only_newer = _trial(clicks=(Click(5, 2),))
    a = run(make_recognizer("BOIR-AIRM"), trial).log_belief
    b = run(make_recognizer("BOIR-AIRM"), only_newer).log_belief
    np.testing.assert_allclose(a[5:], b[5:], atol=1e-12)
    assert not np.allclose(a[:5], b[:5])


def test_plain_boir_ignores_clicks() -> None:
    with_clicks = _trial(clicks=(Click(2, 1),))
    without = _trial()
    np.testing.assert_allclose(run(BOIR(), with_clicks).log_belief, run(BOIR(), without).log_belief)


def test_ecf_by_hand_is_memoryless() -> None:
    rec = ECF(heading_gain=10.0)
    obs = StepObservation(
        angle_deg=np.array([0.0, 0.0]),
        path_m=np.array([1.0, 1.0]),
        euclid_m=np.array([1.0, 2.0]),
        term_deg=np.array([180.0, 90.0]),
    )
    # confidences exp(-1) and exp(-2 + 5 - 10)
    c = np.array([math.exp(-1.0), math.exp(-7.0)])
    assert rec.step(obs) == pytest.approx(c / c.sum())
    assert rec.step(obs) == pytest.approx(c / c.sum())  # no memory


def test_ecf_needs_term() -> None:
    obs = StepObservation(
        angle_deg=np.array([0.0, 0.0]), path_m=np.array([1.0, 1.0]), euclid_m=np.array([1.0, 2.0])
    )
    with pytest.raises(DataError, match="term_deg"):
        ECF().step(obs)
    assert ECFGeometric().step(obs).sum() == pytest.approx(1.0)


def test_rbii1_by_hand() -> None:
    rec = RBII1(rate_per_m=2.0, switch_probability=0.2)
    obs = StepObservation(
        angle_deg=np.array([0.0, 0.0]), path_m=np.array([1.0, 1.0]), euclid_m=np.array([1.0, 2.0])
    )
    lik = np.array([math.exp(-2.0), math.exp(-4.0)])
    assert rec.step(obs) == pytest.approx(lik / lik.sum())


def test_every_registered_recogniser_follows_the_protocol() -> None:
    for name in method_names():
        rec = make_recognizer(name)
        assert isinstance(rec, Recognizer)
        assert rec.name == name


def test_registry_rejects_unknown_names_and_parameters() -> None:
    with pytest.raises(ParameterError, match="unknown method 'Kalman'"):
        make_recognizer("Kalman")
    with pytest.raises(ParameterError, match="RBII-1"):
        make_recognizer("RBII-1", speed=3)


def test_step_rejects_wrong_shapes_and_nan() -> None:
    rec = BOIR()
    rec.reset(3)
    bad = StepObservation(angle_deg=np.zeros(2), path_m=np.zeros(2), euclid_m=np.zeros(2))
    with pytest.raises(DataError, match=r"shape \(3,\)"):
        rec.step(bad)
    with pytest.raises(DataError, match="NaN"):  # refused when built, before any step
        StepObservation(
            angle_deg=np.array([0.0, np.nan, 1.0]), path_m=np.zeros(3), euclid_m=np.zeros(3)
        )


def test_all_goals_unreachable_keeps_belief() -> None:
    rec = BOIR()
    rec.reset(2)
    ok = StepObservation(
        angle_deg=np.array([0.0, 90.0]), path_m=np.array([1.0, 5.0]), euclid_m=np.array([1.0, 5.0])
    )
    before = rec.step(ok)
    blocked = StepObservation(
        angle_deg=np.array([0.0, 90.0]),
        path_m=np.array([np.inf, np.inf]),
        euclid_m=np.array([1.0, 5.0]),
    )
    after = rec.step(blocked)
    assert not rec.last_step_updated
    assert after == pytest.approx(before)


def test_parameter_validation() -> None:
    with pytest.raises(ParameterError, match="exactly one"):
        AIRMParams(window_steps=10, window_s=10.0)
    with pytest.raises(ParameterError, match="window_steps"):
        AIRMParams(window_steps=0)
    with pytest.raises(ParameterError, match="switch_probability"):
        BOIRParams(switch_probability=2.0)
    with pytest.raises(ParameterError, match="weight_angle"):
        BOIRParams(weight_angle=-1.0)
    with pytest.raises(ParameterError, match="time_s"):
        BOIR(airm=AIRMParams(window_steps=None, window_s=5.0)).step(
            StepObservation(np.zeros(2), np.zeros(2), np.zeros(2)), click=0
        )


@pytest.mark.parametrize("name", method_names())
def test_bad_clicks_and_goal_counts_are_parameter_errors(name: str) -> None:
    rec = make_recognizer(name)
    obs = StepObservation(
        np.array([5.0, 90.0]), np.array([2.0, 6.0]), np.array([2.0, 5.0]), np.array([170.0, 90.0])
    )
    for bad in ("a", 7, -1, True):
        with pytest.raises(ParameterError, match=r"click: expected a goal index in 0\.\.1"):
            rec.step(obs, click=bad)  # type: ignore[arg-type]
    for n in (0, 1):
        with pytest.raises(ParameterError, match="n_goals"):
            rec.reset(n)
    rec.reset(2)
    assert rec.step(obs).sum() == pytest.approx(1.0)


@pytest.mark.parametrize("name", ["ECF", "ECF-geometric"])
def test_memoryless_recognisers_name_a_nan_field(name: str) -> None:
    make_recognizer(name)
    # Refused when the observation is built, before any recogniser sees it (StepObservation
    # validates like Observations; tests/test_validation_parity.py holds every path to it).
    with pytest.raises(DataError, match=r"observation\.euclid_m: contains NaN"):
        StepObservation(
            np.array([5.0, 90.0]),
            np.array([2.0, 6.0]),
            np.array([np.nan, 5.0]),
            np.array([170.0, 90.0]),
        )
