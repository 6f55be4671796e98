"""Tests of boir.scoring.metrics: accuracy, log-loss, half-up rounding and trial scores."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.special import logsumexp

from boir.errors import DataError, ParameterError, TruthError
from boir.scoring.metrics import (
    TrialScore,
    accuracy,
    logloss,
    paper_round_accuracy,
    paper_round_logloss,
    paper_rounded,
    round_half_up,
    score,
    score_trial,
)
from boir.trial import Trace

LN10 = math.log(10.0)


# --- accuracy -------------------------------------------------------------------------------


def test_accuracy_by_hand() -> None:
    # steps 0, 1 and 3 agree, step 2 does not: 3 / 4 = 75 %
    assert accuracy([0, 1, 1, 2], [0, 1, 2, 2]) == 75.0
    assert accuracy(np.array([2, 2, 2]), np.array([2, 2, 2])) == 100.0
    assert accuracy([0, 0, 0], [1, 2, 1]) == 0.0
    # 1 of 3: 33.33... %
    assert accuracy([1, 0, 0], [1, 1, 1]) == pytest.approx(100.0 / 3.0)


@pytest.mark.parametrize(
    ("estimate", "truth", "message"),
    [
        ([], [], "empty"),
        ([0, 1], [0, 1, 1], "2 steps but truth has 3"),
        ([[0, 1]], [[0, 1]], "1-d"),
        ([0.0, 1.0], [0, 1], "integer"),
    ],
)
def test_accuracy_rejects_bad_input(estimate: object, truth: object, message: str) -> None:
    with pytest.raises(DataError, match=message):
        accuracy(estimate, truth)  # type: ignore[arg-type]


@given(
    st.integers(min_value=1, max_value=60).flatmap(
        lambda n: st.tuples(
            hnp.arrays(np.int64, n, elements=st.integers(0, 4)),
            hnp.arrays(np.int64, n, elements=st.integers(0, 4)),
        )
    )
)
def test_accuracy_is_a_percentage(pair: tuple[np.ndarray, np.ndarray]) -> None:
    estimate, truth = pair
    value = accuracy(estimate, truth)
    assert 0.0 <= value <= 100.0
    assert value == pytest.approx(100.0 * np.mean(estimate == truth))


# --- log-loss -------------------------------------------------------------------------------


def test_log_loss_by_hand() -> None:
    # -log10 0.9 = 0.0457574906, -log10 0.5 = 0.3010299957; mean = 0.1733937431
    value = logloss(np.log([[0.1, 0.9], [0.5, 0.5]]), [1, 0])
    assert value == pytest.approx(0.1733937431, abs=1e-10)


def test_log_loss_of_a_certain_correct_belief_is_zero() -> None:
    assert logloss([[0.0, -np.inf], [-np.inf, 0.0]], [0, 1]) == 0.0


def test_log_loss_is_unclipped_for_tiny_probabilities() -> None:
    # P(true) = 1e-73, as RBII-1 reaches: exactly 73 per step
    row = [math.log1p(-1e-73), -73.0 * LN10]
    assert logloss([row, row], [1, 1]) == pytest.approx(73.0, rel=1e-12)
    # P(true) = e^-800 underflows to 0 as a float; still 800 / ln 10 = 347.4355855...
    assert logloss([[0.0, -800.0]], [1]) == pytest.approx(800.0 / LN10, rel=1e-12)
    assert logloss([[0.0, -1e4]], [1]) == pytest.approx(4342.944819032518, rel=1e-12)


def test_log_loss_is_inf_when_the_true_goal_has_probability_zero() -> None:
    assert logloss([[0.0, -np.inf]], [1]) == math.inf


def test_log_loss_rounding_noise_above_zero_counts_as_zero() -> None:
    # log P = +1e-12 can only be rounding error of a normalised row
    assert logloss([[1e-12, -40.0]], [0]) == 0.0


@pytest.mark.parametrize(
    ("log_belief", "truth", "error", "message"),
    [
        ([[np.nan, 0.0]], [1], DataError, "NaN"),
        ([[np.inf, 0.0]], [1], DataError, r"\+inf"),
        ([[math.log(0.5), math.log(0.6)]], [0], DataError, "not normalised"),
        ([[-np.inf, -np.inf]], [0], DataError, "not normalised"),
        ([[0.0, -np.inf]], [2], TruthError, "goal index 2"),
        ([[0.0, -np.inf]], [-1], TruthError, "goal index -1"),
        ([[0.0, -np.inf]], [0, 0], DataError, "1 steps but truth has 2"),
        ([0.0, -np.inf], [0], DataError, r"\(T, N\)"),
        (np.zeros((0, 2)), np.zeros(0, dtype=np.int64), DataError, r"\(T, N\)"),
        ([["a", "b"]], [0], DataError, "numbers"),
    ],
)
def test_log_loss_rejects_bad_input(
    log_belief: object, truth: object, error: type[Exception], message: str
) -> None:
    with pytest.raises(error, match=message):
        logloss(log_belief, truth)  # type: ignore[arg-type]


@given(
    st.integers(min_value=1, max_value=30).flatmap(
        lambda t: st.integers(min_value=2, max_value=6).flatmap(
            lambda n: st.tuples(
                hnp.arrays(np.float64, (t, n), elements=st.floats(-800.0, 800.0)),
                hnp.arrays(np.int64, t, elements=st.integers(0, n - 1)),
            )
        )
    )
)
def test_log_loss_is_non_negative_for_normalised_beliefs(
    case: tuple[np.ndarray, np.ndarray],
) -> None:
    logits, truth = case
    log_belief = logits - logsumexp(logits, axis=1, keepdims=True)
    value = logloss(log_belief, truth)
    assert value >= 0.0
    expected = -np.mean(log_belief[np.arange(truth.size), truth]) / LN10
    assert value == pytest.approx(max(expected, 0.0), rel=1e-9, abs=1e-12)


# --- rounding -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "decimals", "expected"),
    [
        (0.125, 2, 0.13),  # binary 0.125 exactly; half up, not to even
        (84.5, 0, 85.0),
        (85.5, 0, 86.0),
        (0.5, 0, 1.0),
        (2.5, 0, 3.0),  # round() would give 2
        (2.675, 2, 2.68),  # stored 2.67499999...; its shortest repr is 2.675
        (1.005, 2, 1.01),  # round() gives 1.0
        (-0.5, 0, -1.0),  # halves go away from zero
        (-2.675, 2, -2.68),
        (84.49, 0, 84.0),
        (0.0, 2, 0.0),
        (12350.0, -2, 12400.0),
        (12349.0, -2, 12300.0),
        (1e300, 2, 1e300),
        (7, 0, 7.0),
    ],
)
def test_round_half_up(value: float, decimals: int, expected: float) -> None:
    assert round_half_up(value, decimals) == expected


def test_round_half_up_takes_numpy_floats_and_never_returns_negative_zero() -> None:
    # repr(np.float64(0.125)) is "np.float64(0.125)" in numpy 2; must still work
    assert round_half_up(np.float64(0.125), 2) == 0.13
    assert round_half_up(np.float64(2.675), np.int64(2)) == 2.68  # type: ignore[arg-type]
    result = round_half_up(-0.001, 2)
    assert result == 0.0
    assert math.copysign(1.0, result) == 1.0


def test_round_half_up_non_finite() -> None:
    assert round_half_up(math.inf, 2) == math.inf
    assert round_half_up(-math.inf, 0) == -math.inf
    with pytest.raises(ParameterError, match="NaN"):
        round_half_up(math.nan, 2)
    with pytest.raises(ParameterError, match="decimals"):
        round_half_up(1.0, True)
    with pytest.raises(ParameterError, match="decimals"):
        round_half_up(1.0, 2.0)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="number"):
        round_half_up("x", 2)  # type: ignore[arg-type]


@given(st.floats(-1e6, 1e6), st.integers(0, 6))
def test_round_half_up_moves_by_at_most_half_a_unit(value: float, decimals: int) -> None:
    rounded = round_half_up(value, decimals)
    assert abs(rounded - value) <= 0.5 * 10.0**-decimals * (1 + 1e-9) + 1e-9 * abs(value)
    assert round_half_up(rounded, decimals) == rounded


def test_paper_rounding_helpers() -> None:
    assert paper_round_accuracy(84.5) == 85.0
    assert paper_round_accuracy(84.4999) == 84.0
    assert paper_round_accuracy(100.0) == 100.0
    assert paper_round_logloss(0.125) == 0.13
    assert paper_round_logloss(0.2249) == 0.22
    assert paper_round_logloss(13.3449) == 13.34
    assert paper_round_logloss(2.675) == 2.68


# --- scores ---------------------------------------------------------------------------------


def test_score_by_hand() -> None:
    trace = Trace("BOIR", np.log([[0.9, 0.1], [0.4, 0.6], [0.5, 0.5]]))
    s = score(trace, [0, 0, 1], scenario="1", trial=4)
    # estimates 0, 1, 0 (first index on the tie) vs truth 0, 0, 1: 1 of 3 correct
    assert s.accuracy == pytest.approx(100.0 / 3.0)
    assert trace.estimate.tolist() == [0, 1, 0]
    # (-log10 0.9 - log10 0.4 - log10 0.5) / 3 = (0.0457575 + 0.3979400 + 0.3010300) / 3
    assert s.logloss == pytest.approx(0.2482425, abs=1e-7)
    assert (s.scenario, s.trial, s.method, s.n_steps) == ("1", 4, "BOIR", 3)


def test_score_trial_matches_score() -> None:
    log_belief = np.log([[0.2, 0.3, 0.5], [0.6, 0.3, 0.1]])
    a = score_trial("3", 2, "ECF", log_belief, [2, 1])
    b = score(Trace("ECF", log_belief), np.array([2, 1]), "3", 2)
    assert a == b
    assert a.accuracy == 50.0
    assert a.logloss == pytest.approx((-math.log10(0.5) - math.log10(0.3)) / 2)


def test_score_rejects_truth_of_the_wrong_length() -> None:
    with pytest.raises(DataError, match="2 steps but truth has 3"):
        score(Trace("BOIR", np.log([[0.5, 0.5], [0.5, 0.5]])), [0, 1, 1], "1", 1)


def test_paper_rounded() -> None:
    s = TrialScore("2", 7, "RBII-1", 120, 84.5, 0.125)
    r = paper_rounded(s)
    assert r == TrialScore("2", 7, "RBII-1", 120, 85.0, 0.13)
    assert s.accuracy == 84.5  # the original is untouched


def test_trial_score_is_frozen_and_coerces_numbers() -> None:
    s = TrialScore("1", np.int64(3), "BOIR", 10, np.float64(50.0), 1)  # type: ignore[arg-type]
    assert type(s.trial) is int
    assert type(s.accuracy) is float
    assert type(s.logloss) is float
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.accuracy = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"accuracy": 100.5}, r"\[0, 100\]"),
        ({"accuracy": -1.0}, r"\[0, 100\]"),
        ({"accuracy": math.nan}, "NaN"),
        ({"logloss": math.nan}, "NaN"),
        ({"logloss": "x"}, "number"),
        ({"logloss": -0.1}, ">= 0"),
        ({"n_steps": 0}, "n_steps"),
        ({"trial": True}, "trial"),
        ({"trial": 1.0}, "trial"),
        ({"method": ""}, "method"),
        ({"scenario": 1}, "scenario"),
    ],
)
def test_trial_score_validates(kwargs: dict[str, object], message: str) -> None:
    fields: dict[str, object] = {
        "scenario": "1",
        "trial": 1,
        "method": "BOIR",
        "n_steps": 5,
        "accuracy": 50.0,
        "logloss": 0.3,
    }
    fields.update(kwargs)
    with pytest.raises(DataError, match=message):
        TrialScore(**fields)  # type: ignore[arg-type]
