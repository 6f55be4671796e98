"""Probability laws of the filter, checked with hypothesis."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from boir.filters.bayes import predict
from boir.filters.methods import make_recognizer
from boir.filters.models import airm_action
from boir.filters.recognizers import (
    PAPER_AIRM,
    boir_log_beliefs,
    ecf_geometric_log_beliefs,
    ecf_log_beliefs,
    rbii1_log_beliefs,
    run,
)
from boir.trial import Click, Observations, Trial

FAST = settings(max_examples=40, deadline=None)


@st.composite
def trials(draw: st.DrawFn) -> Trial:
    n_goals = draw(st.integers(2, 5))
    n_steps = draw(st.integers(1, 25))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    # Distances up to 1e300: the log-space filter must stay normalised at any magnitude.
    scale = draw(st.sampled_from([1.0, 30.0, 200.0, 1e17, 1e300]))
    euclid = rng.uniform(0.0, scale, (n_steps, n_goals))
    obs = Observations(
        angle_deg=rng.uniform(0, 180, (n_steps, n_goals)),
        path_m=euclid * rng.uniform(1, 2, (n_steps, n_goals)),
        euclid_m=euclid,
        term_deg=rng.uniform(0, 180, (n_steps, n_goals)),
    )
    n_clicks = draw(st.integers(0, 3))
    steps = sorted(int(s) for s in rng.integers(0, n_steps, n_clicks))
    clicks = tuple(Click(s, int(rng.integers(0, n_goals))) for s in steps)
    return Trial(
        "p",
        1,
        tuple(f"g{k}" for k in range(n_goals)),
        np.arange(n_steps, dtype=np.float64) * 0.5,
        obs,
        truth_sequence=(0,),
        clicks=clicks,
    )


def _all_methods(trial: Trial) -> dict[str, np.ndarray]:
    obs = trial.observations
    return {
        "BOIR": boir_log_beliefs(obs),
        "BOIR-AIRM": boir_log_beliefs(obs, trial.click_goal_per_step, airm=PAPER_AIRM),
        "RBII-1": rbii1_log_beliefs(obs, rate_per_m=10.0),
        "ECF": ecf_log_beliefs(obs),
        "ECF-geometric": ecf_geometric_log_beliefs(obs),
    }


@FAST
@given(trials())
def test_belief_stays_on_the_simplex(trial: Trial) -> None:
    for log_belief in _all_methods(trial).values():
        assert np.isfinite(log_belief).all() or np.isneginf(log_belief).any()
        assert not np.isnan(log_belief).any()
        assert (log_belief <= 1e-12).all()
        np.testing.assert_allclose(np.exp(log_belief).sum(axis=1), 1.0, rtol=1e-12)


@FAST
@given(trials(), st.data())
def test_permuting_goals_permutes_the_belief(trial: Trial, data: st.DataObject) -> None:
    perm = np.array(data.draw(st.permutations(range(trial.n_goals))))
    inverse = np.argsort(perm)
    obs = trial.observations
    assert obs.term_deg is not None
    permuted = Trial(
        "p",
        1,
        tuple(trial.goal_names[k] for k in perm),
        trial.time_s,
        Observations(
            angle_deg=obs.angle_deg[:, perm],
            path_m=obs.path_m[:, perm],
            euclid_m=obs.euclid_m[:, perm],
            term_deg=obs.term_deg[:, perm],
        ),
        truth_sequence=(0,),
        clicks=tuple(Click(c.step, int(inverse[c.goal])) for c in trial.clicks),
    )
    original, shuffled = _all_methods(trial), _all_methods(permuted)
    for name in original:
        np.testing.assert_allclose(shuffled[name], original[name][:, perm], atol=1e-9)


@FAST
@given(st.lists(st.floats(0.01, 1.0), min_size=2, max_size=6))
def test_zero_switch_probability_leaves_the_prior_unchanged(weights: list[float]) -> None:
    log_prior = np.log(np.array(weights) / sum(weights))
    with np.errstate(divide="ignore"):
        identity = np.log(np.eye(len(weights)))
    np.testing.assert_allclose(predict(log_prior, identity), log_prior, atol=1e-12)


@FAST
@given(st.integers(2, 6), st.integers(1, 30), st.floats(-50, 100, allow_nan=False))
def test_airm_has_no_effect_outside_its_window(n: int, window: int, elapsed: float) -> None:
    action = airm_action(n, 0, elapsed, window=window)
    inside = 0 <= elapsed < window
    assert (action is not None) == inside
    if action is not None:
        assert abs(action.sum() - 1.0) < 1e-12
        assert action[0] >= 0.35 - 1e-12


@FAST
@given(trials())
def test_airm_matches_boir_before_the_first_click_and_after_its_window(trial: Trial) -> None:
    plain = boir_log_beliefs(trial.observations)
    airm = run(make_recognizer("BOIR-AIRM", airm=PAPER_AIRM), trial).log_belief
    first = trial.clicks[0].step if trial.clicks else trial.n_steps
    np.testing.assert_allclose(airm[:first], plain[:first], atol=1e-12)
    if trial.clicks:
        # After the last click's window, one AIRM step is one plain BOIR step from its belief.
        end = trial.clicks[-1].step + PAPER_AIRM.window_steps  # type: ignore[operator]
        if end + 1 < trial.n_steps:
            from boir.filters.bayes import filter_step
            from boir.filters.models import boir_log_likelihood, sticky_transition

            obs = trial.observations
            log_t = np.log(sticky_transition(trial.n_goals))
            lik = boir_log_likelihood(obs.angle_deg[end + 1], obs.path_m[end + 1])
            expected, _ = filter_step(airm[end], log_t, lik)
            np.testing.assert_allclose(airm[end + 1], expected, atol=1e-12)
