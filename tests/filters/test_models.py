"""The models of BOIR and the baselines against values computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import ParameterError
from boir.filters.models import (
    airm_action,
    airm_log_prior,
    boir_log_likelihood,
    distance_log_likelihood,
    ecf_geometric_log_confidence,
    ecf_log_confidence,
    sticky_transition,
)


def test_boir_likelihood_two_goals_by_hand() -> None:
    # goal 1: angle 0, path 5 m -> exp(-(0/180)/0.6) * exp(-(5/25)/0.4) = exp(-0.5)
    # goal 2: angle 90, path 10 m -> exp(-(0.5)/0.6) * exp(-(0.4)/0.4) = exp(-0.8333... - 1)
    got = boir_log_likelihood([0.0, 90.0], [5.0, 10.0])
    assert got == pytest.approx([-0.5, -(0.5 / 0.6) - 1.0], abs=1e-12)


def test_boir_likelihood_three_goals_by_hand() -> None:
    # angles 0, 45, 180 deg; paths 0, 12.5, 25 m
    got = np.exp(boir_log_likelihood([0.0, 45.0, 180.0], [0.0, 12.5, 25.0]))
    expected = [
        1.0,
        math.exp(-0.25 / 0.6) * math.exp(-0.5 / 0.4),
        math.exp(-1 / 0.6) * math.exp(-1 / 0.4),
    ]
    assert got == pytest.approx(expected, rel=1e-12)


def test_boir_likelihood_custom_weights_and_maxima() -> None:
    got = boir_log_likelihood(
        30.0, 4.0, weight_angle=0.5, weight_path=0.5, angle_max_deg=60.0, path_max_m=8.0
    )
    assert float(got) == pytest.approx(-(0.5 / 0.5) - (0.5 / 0.5))


def test_unreachable_goal_has_zero_likelihood() -> None:
    got = boir_log_likelihood([10.0, 10.0], [3.0, math.inf])
    assert np.isneginf(got[1])
    assert np.isfinite(got[0])


def test_boir_likelihood_works_on_whole_trials() -> None:
    angle = np.array([[0.0, 90.0], [45.0, 45.0]])
    path = np.array([[5.0, 10.0], [1.0, 2.0]])
    got = boir_log_likelihood(angle, path)
    assert got.shape == (2, 2)
    assert got[1, 0] == pytest.approx(-(0.25 / 0.6) - (0.04 / 0.4))


@pytest.mark.parametrize("field", ["weight_angle", "weight_path", "angle_max_deg", "path_max_m"])
def test_boir_likelihood_rejects_non_positive_parameters(field: str) -> None:
    with pytest.raises(ParameterError, match=field):
        boir_log_likelihood(1.0, 1.0, **{field: 0.0})


def test_rbii1_likelihood_by_hand() -> None:
    assert distance_log_likelihood([2.0, 0.5, 10.0], rate_per_m=10.0).tolist() == [
        -20.0,
        -5.0,
        -100.0,
    ]
    with pytest.raises(ParameterError, match="rate_per_m"):
        distance_log_likelihood(1.0, rate_per_m=-1.0)


def test_ecf_confidence_by_hand() -> None:
    # exp(-d) * exp(k*term/180 - k): term 180 -> exp(-d); term 90, k 10 -> exp(-d - 5)
    got = ecf_log_confidence([1.0, 2.0, 3.0], [180.0, 90.0, 0.0], heading_gain=10.0)
    assert got.tolist() == pytest.approx([-1.0, -7.0, -13.0])


def test_ecf_geometric_confidence_by_hand() -> None:
    # exp(-d) * exp(-k*angle/180): angle 0 -> exp(-d); angle 36, k 5 -> exp(-d - 1)
    got = ecf_geometric_log_confidence([1.0, 2.0], [0.0, 36.0], heading_gain=5.0)
    assert got.tolist() == pytest.approx([-1.0, -3.0])


def test_sticky_transition_two_and_three_goals() -> None:
    assert sticky_transition(2, switch_probability=0.2) == pytest.approx(
        np.array([[0.8, 0.2], [0.2, 0.8]])
    )
    three = sticky_transition(3, switch_probability=0.3)
    assert three == pytest.approx(
        np.array([[0.7, 0.15, 0.15], [0.15, 0.7, 0.15], [0.15, 0.15, 0.7]])
    )
    assert three.sum(axis=1) == pytest.approx([1.0, 1.0, 1.0])


@pytest.mark.parametrize("bad", [-0.1, 1.1, math.nan])
def test_sticky_transition_rejects_bad_switch_probability(bad: float) -> None:
    with pytest.raises(ParameterError, match="switch_probability"):
        sticky_transition(3, switch_probability=bad)


def test_sticky_transition_needs_two_goals() -> None:
    with pytest.raises(ParameterError, match="n_goals"):
        sticky_transition(1)


def test_airm_prior_by_hand() -> None:
    # [λ for the clicked goal, (1-λ)/(N-1) for the others]
    assert np.exp(airm_log_prior(3, 0)).tolist() == pytest.approx([0.95, 0.025, 0.025])
    assert np.exp(airm_log_prior(2, 1, activated_belief=0.8)).tolist() == pytest.approx([0.2, 0.8])


def test_airm_action_decays_linearly_over_the_window() -> None:
    # R = (0.95 - 0.35) / 10 = 0.06 per step
    at = {j: airm_action(3, 1, j, window=10) for j in (0, 5, 9, 10, -1)}
    assert at[0] is not None
    assert at[0].tolist() == pytest.approx([0.025, 0.95, 0.025])
    assert at[5] is not None
    assert at[5].tolist() == pytest.approx([0.175, 0.65, 0.175])
    assert at[9] is not None
    assert at[9].tolist() == pytest.approx([0.295, 0.41, 0.295])
    assert at[10] is None
    assert at[-1] is None


def test_airm_action_in_seconds_window() -> None:
    # window 10 s, 2.5 s after the click: 0.95 - 0.06 * 2.5 = 0.8
    got = airm_action(2, 0, 2.5, window=10.0)
    assert got is not None
    assert got.tolist() == pytest.approx([0.8, 0.2])
    assert airm_action(2, 0, 11.0, window=10.0) is None


def test_airm_rejects_bad_parameters() -> None:
    with pytest.raises(ParameterError, match="threshold_belief"):
        airm_action(3, 0, 0, window=10, activated_belief=0.5, threshold_belief=0.6)
    with pytest.raises(ParameterError, match="activated_belief"):
        airm_log_prior(3, 0, activated_belief=1.0)
    with pytest.raises(ParameterError, match="selected goal"):
        airm_action(3, 3, 0, window=10)
    with pytest.raises(ParameterError, match="window"):
        airm_action(3, 0, 0, window=0)
