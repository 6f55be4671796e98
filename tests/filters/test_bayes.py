"""The log-space Bayes filter against hand-computed posteriors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import ParameterError
from boir.filters.bayes import (
    add_goal_log_belief,
    filter_step,
    log_normalize,
    log_uniform,
    predict,
    remove_goal_log_belief,
    run_filter,
    update,
)


def test_predict_orientation_with_an_asymmetric_matrix() -> None:
    # transition[i, j] = P(goal_t = j | goal_{t-1} = i); from goal 1, half moves to goal 0.
    with np.errstate(divide="ignore"):
        log_t = np.log(np.array([[1.0, 0.0], [0.5, 0.5]]))
    got = np.exp(predict(np.log([0.2, 0.8]), log_t))
    # prior @ T = [0.2*1 + 0.8*0.5, 0.2*0 + 0.8*0.5]
    assert got.tolist() == pytest.approx([0.6, 0.4])


def test_predict_keeps_tiny_probabilities_exact() -> None:
    log_prior = np.array([0.0, -800.0])  # e^-800 underflows as a float, not as a log
    with np.errstate(divide="ignore"):
        identity = np.log(np.eye(2))
    got = predict(log_prior, identity)
    assert got.tolist() == pytest.approx([0.0, -800.0])


def test_two_goal_boir_steps_by_hand() -> None:
    # uniform prior, sticky Δ = 0.2, likelihoods exp(-0.5) and exp(-1.8333...)
    log_t = np.log([[0.8, 0.2], [0.2, 0.8]])
    lik = np.array([-0.5, -(0.5 / 0.6) - 1.0])
    l1, l2 = math.exp(lik[0]), math.exp(lik[1])
    p1 = l1 / (l1 + l2)
    post1, ok = filter_step(np.log([0.5, 0.5]), log_t, lik)
    assert ok
    assert np.exp(post1)[0] == pytest.approx(p1)
    q1 = 0.8 * p1 + 0.2 * (1 - p1)
    p2 = q1 * l1 / (q1 * l1 + (1 - q1) * l2)
    post2, _ = filter_step(post1, log_t, lik)
    assert np.exp(post2)[0] == pytest.approx(p2)


def test_three_goal_update_with_action_by_hand() -> None:
    log_t = np.log(np.array([[0.8, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8]]))
    prior = np.array([0.95, 0.025, 0.025])
    lik = np.array([0.2, 0.5, 0.3])
    action = np.array([0.95, 0.025, 0.025])
    predicted = prior @ np.exp(log_t)
    joint = predicted * lik * action
    got, ok = filter_step(np.log(prior), log_t, np.log(lik), np.log(action))
    assert ok
    assert np.exp(got) == pytest.approx(joint / joint.sum())


def test_update_and_normalize() -> None:
    assert np.exp(update(np.log([0.5, 0.5]), np.log([0.3, 0.1]))).tolist() == pytest.approx(
        [0.75, 0.25]
    )
    assert np.exp(log_normalize([0.0, math.log(3.0)])).tolist() == pytest.approx([0.25, 0.75])
    assert np.exp(log_uniform(4)).tolist() == pytest.approx([0.25] * 4)


def test_normalize_rejects_all_zero_weights() -> None:
    with pytest.raises(ParameterError, match="zero weight"):
        log_normalize([-math.inf, -math.inf])


def test_zero_evidence_keeps_the_belief() -> None:
    prior = np.log([0.3, 0.7])
    got, ok = filter_step(prior, np.log([[0.8, 0.2], [0.2, 0.8]]), np.array([-np.inf, -np.inf]))
    assert not ok
    assert got.tolist() == prior.tolist()


def test_run_filter_resets_and_actions() -> None:
    log_t = np.log([[0.8, 0.2], [0.2, 0.8]])
    lik = np.log(np.array([[0.5, 0.5], [0.5, 0.5]]))  # uninformative
    resets: list[np.ndarray | None] = [None, np.log([0.9, 0.1])]
    actions: list[np.ndarray | None] = [None, np.log([0.9, 0.1])]
    out = run_filter(lik, log_t, log_resets=resets, log_actions=actions)
    assert np.exp(out[0]).tolist() == pytest.approx([0.5, 0.5])
    predicted = np.array([0.9 * 0.8 + 0.1 * 0.2, 0.9 * 0.2 + 0.1 * 0.8])
    joint = predicted * np.array([0.9, 0.1])
    assert np.exp(out[1]) == pytest.approx(joint / joint.sum())


@pytest.mark.parametrize("delta", [0.0, 0.2, 0.5, 0.75, 0.9, 1.0])
@pytest.mark.parametrize("n_goals", [2, 3, 5])
def test_sticky_kernel_matches_the_general_matrix_form(delta: float, n_goals: int) -> None:
    from boir.filters.bayes import predict_sticky, run_sticky_filter
    from boir.filters.models import sticky_transition

    rng = np.random.default_rng(n_goals)
    with np.errstate(divide="ignore"):
        log_t = np.log(sticky_transition(n_goals, switch_probability=delta))
    lik = np.log(rng.uniform(1e-6, 1.0, (20, n_goals)))
    lik[3, 0] = -800.0  # far below what a float holds as a probability
    general = run_filter(lik, log_t)
    np.testing.assert_allclose(run_sticky_filter(lik, delta), general, atol=1e-9)
    prior = general[5]
    np.testing.assert_allclose(
        predict_sticky(prior.tolist(), delta), predict(prior, log_t), atol=1e-12
    )


def test_sticky_kernel_rejects_nan() -> None:
    from boir.errors import DataError
    from boir.filters.bayes import sticky_filter_step

    with pytest.raises(DataError, match="NaN"):
        sticky_filter_step([math.log(0.5)] * 2, 0.2, [0.0, math.nan])


# ---- goals that come and go: the redistribution rules -----------------------------------------


def test_adding_a_goal_by_hand() -> None:
    # N_new = 3: the new goal 1/3, the others times 2/3.
    out = [math.exp(v) for v in add_goal_log_belief([math.log(0.8), math.log(0.2)])]
    assert out == pytest.approx([0.8 * 2 / 3, 0.2 * 2 / 3, 1 / 3], abs=1e-15)
    out = [math.exp(v) for v in add_goal_log_belief([math.log(p) for p in (0.5, 0.25, 0.25)])]
    assert out == pytest.approx([0.375, 0.1875, 0.1875, 0.25], abs=1e-15)


def test_removing_a_goal_by_hand() -> None:
    b = [math.log(p) for p in (0.5, 0.3, 0.2)]
    assert [math.exp(v) for v in remove_goal_log_belief(b, 0)] == pytest.approx([0.6, 0.4])
    assert [math.exp(v) for v in remove_goal_log_belief(b, 2)] == pytest.approx([0.625, 0.375])
    # All the mass on the removed goal: uniform over the rest.
    lone = [0.0, -math.inf, -math.inf]
    assert [math.exp(v) for v in remove_goal_log_belief(lone, 0)] == [0.5, 0.5]
    with pytest.raises(ParameterError, match="goal index"):
        remove_goal_log_belief(b, 3)
