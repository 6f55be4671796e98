"""Recursive Bayes filter over a finite set of goals, in log space.

The vocabulary is the usual one: the *prior* is the belief carried from the last step, the
*predicted* belief is the prior pushed through the transition model, the *likelihood* comes
from the observation model, and the *posterior* is their normalised product (Eq. 1 of the
paper). Everything is natural-log; nothing here ever exponentiates a belief that could
underflow, so a posterior of 1e-300 keeps its exact value.

Examples
--------
>>> import numpy as np
>>> log_prior = np.log([0.5, 0.5])
>>> log_transition = np.log([[0.8, 0.2], [0.2, 0.8]])
>>> log_predicted = predict(log_prior, log_transition)
>>> posterior = update(log_predicted, np.log([0.3, 0.1]))
>>> np.exp(posterior).round(3).tolist()
[0.75, 0.25]
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError
from boir.trial import VECTOR_MIN_GOALS, FloatArray, Floats

__all__ = [
    "add_goal_log_belief",
    "filter_step",
    "log_normalize",
    "log_normalize_values",
    "log_uniform",
    "predict",
    "predict_sticky",
    "remove_goal_log_belief",
    "run_filter",
    "run_sticky_filter",
    "sticky_filter_step",
    "update",
]


def log_uniform(n_goals: int) -> FloatArray:
    """The uniform log-belief over ``n_goals`` goals."""
    return np.full(int(n_goals), -np.log(float(n_goals)), dtype=np.float64)


def _shifted_log_normalize(values: FloatArray) -> FloatArray | None:
    """``values - logsumexp(values)``, or None when every value is ``-inf``.

    The peak is subtracted before the log-sum is: ``(v - peak) - log(sum(exp(v - peak)))``. With
    ``v - logsumexp(v)`` instead, log-weights of magnitude 1e17 would lose the log-sum to
    rounding and come out unnormalised.
    """
    peak = float(np.max(values))
    if peak == -np.inf:
        return None
    if peak == np.inf or np.isnan(peak) or np.isnan(values).any():
        raise ParameterError(f"log-belief: expected values below +inf and not NaN, got {values}")
    shifted = values - peak
    out: FloatArray = shifted - float(np.log(np.sum(np.exp(shifted))))
    return out


def log_normalize(log_weights: npt.ArrayLike) -> FloatArray:
    """Normalise unnormalised log-weights so that their exponentials sum to 1.

    Raises ParameterError when every weight is zero (all ``-inf``): no distribution exists.

    Examples
    --------
    >>> import numpy as np
    >>> np.exp(log_normalize(np.log([2.0, 6.0]))).round(6).tolist()
    [0.25, 0.75]
    """
    out = _shifted_log_normalize(np.asarray(log_weights, dtype=np.float64))
    if out is None:
        raise ParameterError("log-weights: every goal has zero weight; cannot normalise")
    return out


def predict(log_prior: FloatArray, log_transition: FloatArray) -> FloatArray:
    """The predicted belief ``prior @ transition`` (Eq. 1, second term), in log space.

    ``log_transition[i, j] = log P(goal_t = j | goal_{t-1} = i)``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.log([[0.9, 0.1], [0.5, 0.5]])  # from goal 1, half the mass moves to goal 0
    >>> np.exp(predict(np.log([0.2, 0.8]), t)).round(6).tolist()
    [0.58, 0.42]
    """
    joint = log_prior[:, None] + log_transition
    peak = np.max(joint, axis=0)
    peak = np.where(np.isfinite(peak), peak, 0.0)
    with np.errstate(divide="ignore"):
        out: FloatArray = np.log(np.sum(np.exp(joint - peak), axis=0)) + peak
    return out


def update(
    log_predicted: FloatArray, log_likelihood: FloatArray, log_action: FloatArray | None = None
) -> FloatArray:
    """The posterior: normalised ``likelihood * predicted [* action]`` (Eq. 1), in log space.

    Raises ParameterError if the product is zero for every goal; callers that can meet that
    case (every goal unreachable) check for it first and keep their belief.
    """
    joint = log_predicted + log_likelihood
    if log_action is not None:
        joint = joint + log_action
    return log_normalize(joint)


def filter_step(
    log_prior: FloatArray,
    log_transition: FloatArray,
    log_likelihood: FloatArray,
    log_action: FloatArray | None = None,
) -> tuple[FloatArray, bool]:
    """One predict-update cycle; returns ``(log_posterior, updated)``.

    When the evidence is zero for every goal (for example, every goal is unreachable), no
    posterior exists: the prior is returned unchanged with ``updated=False``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.log([[0.8, 0.2], [0.2, 0.8]])
    >>> post, ok = filter_step(np.log([0.5, 0.5]), t, np.array([-np.inf, -np.inf]))
    >>> ok, np.exp(post).tolist()
    (False, [0.5, 0.5])
    """
    joint = predict(log_prior, log_transition) + log_likelihood
    if log_action is not None:
        joint = joint + log_action
    out = _shifted_log_normalize(joint)
    if out is None:
        return log_prior, False
    return out, True


def run_filter(
    log_likelihood: FloatArray,
    log_transition: FloatArray,
    *,
    log_prior: FloatArray | None = None,
    log_resets: list[FloatArray | None] | None = None,
    log_actions: list[FloatArray | None] | None = None,
) -> FloatArray:
    """Run the recursive filter over a whole trial; the function form of a recogniser.

    At each step t: if ``log_resets[t]`` is given, the running belief is replaced by it (AIRM's
    relabelling of the prior at a click); then predict with the transition (applied at every
    step, the first included); then update with ``log_likelihood[t]`` and, if given,
    ``log_actions[t]``. A step whose likelihood is zero for every goal leaves the belief as
    it was.

    Parameters
    ----------
    log_likelihood : ndarray, shape (T, N)
    log_transition : ndarray, shape (N, N)
    log_prior : ndarray, shape (N,), optional
        The belief before the first step; uniform by default.
    log_resets, log_actions : list of (ndarray or None), length T, optional

    Returns
    -------
    ndarray, shape (T, N)
        The log-posterior after each step.
    """
    n_steps, n_goals = log_likelihood.shape
    belief = log_uniform(n_goals) if log_prior is None else np.asarray(log_prior, np.float64)
    out = np.empty((n_steps, n_goals), dtype=np.float64)
    for t in range(n_steps):
        if log_resets is not None and log_resets[t] is not None:
            belief = np.asarray(log_resets[t], dtype=np.float64)
        action = None if log_actions is None else log_actions[t]
        belief, _ = filter_step(belief, log_transition, log_likelihood[t], action)
        out[t] = belief
    return out


# ---- the per-step kernel for sticky transitions -----------------------------------------
# A streaming update must cost a few microseconds, and numpy's per-call overhead dominates for
# a handful of goals; so the step of the sticky filter (Eq. 1 with Eq. 3) is written on plain
# floats. It is checked against the general matrix form above by the tests.


def _log_add(a: float, b: float) -> float:
    """``log(exp(a) + exp(b))`` without overflow or underflow."""
    if a < b:
        a, b = b, a
    if b == -math.inf:
        return a
    return a + math.log1p(math.exp(b - a))


def predict_sticky(log_prior: Floats, switch_probability: float) -> Floats:
    """The prediction of Eq. 3's sticky transition, ``O(N)`` and in log space.

    With ``stay = 1 - Δ`` and ``move = Δ/(N-1)``, and the prior summing to 1,
    ``predicted_j = move + (stay - move) · prior_j``.

    Examples
    --------
    >>> import math
    >>> [round(math.exp(v), 6) for v in predict_sticky([math.log(0.5), math.log(0.5)], 0.2)]
    [0.5, 0.5]
    >>> [round(math.exp(v), 6) for v in predict_sticky([0.0, -math.inf, -math.inf], 0.3)]
    [0.7, 0.15, 0.15]
    """
    n = len(log_prior)
    stay = 1.0 - switch_probability
    move = switch_probability / (n - 1)
    if move == 0.0:
        # Δ = 0: the identity transition; prediction leaves the prior as it is.
        return list(log_prior)
    gain = stay - move
    log_move = math.log(move)
    if gain > 0.0:
        log_gain = math.log(gain)
        if n >= VECTOR_MIN_GOALS:  # numpy over the goals (the same log-add)
            prior = np.asarray(log_prior, dtype=np.float64)
            return _predict_sticky_array(prior, log_move, log_gain)
        # _log_add(log_move, log_gain + v), inlined as a plain loop (this runs for every goal
        # at every step); log_move is finite here, and b = -inf gives log_move + log1p(0).
        exp, log1p = math.exp, math.log1p
        predicted: list[float] = []
        append = predicted.append
        for v in log_prior:
            b = log_gain + v
            if b <= log_move:
                append(log_move + log1p(exp(b - log_move)))
            else:
                append(b + log1p(exp(log_move - b)))
        return predicted
    if gain == 0.0:
        return [log_move] * n
    # Δ above (N-1)/N moves mass away from the current goal: sum the others explicitly.
    out = []
    for j in range(n):
        others = -math.inf
        for i, v in enumerate(log_prior):
            if i != j:
                others = _log_add(others, v)
        stay_term = math.log(stay) + log_prior[j] if stay > 0.0 else -math.inf
        out.append(_log_add(stay_term, log_move + others))
    return out


def _predict_sticky_array(prior: FloatArray, log_move: float, log_gain: float) -> FloatArray:
    """``log(move + gain · exp(prior))`` over the goals (the case ``gain > 0``)."""
    out: FloatArray = np.logaddexp(log_move, prior + log_gain)
    return out


def log_normalize_values(log_weights: Floats) -> Floats:
    """:func:`log_normalize` on plain floats (the streaming fast path).

    Examples
    --------
    >>> import math
    >>> [round(math.exp(v), 6) for v in log_normalize_values([0.0, math.log(3.0)])]
    [0.25, 0.75]
    """
    if len(log_weights) >= VECTOR_MIN_GOALS:
        weights = np.asarray(log_weights, dtype=np.float64)
        peak = float(weights.max())
    else:
        peak = max(log_weights)
    if peak != peak or peak == math.inf:
        raise DataError(
            f"log-weights: expected values below +inf and not NaN, got {list(log_weights)}"
        )
    if peak == -math.inf:
        raise ParameterError("log-weights: every goal has zero weight; cannot normalise")
    if len(log_weights) >= VECTOR_MIN_GOALS:
        return _normalized(weights - peak, log_weights)
    shifted = [v - peak for v in log_weights]
    total = math.log(math.fsum(math.exp(v) for v in shifted))
    if total != total:
        raise DataError(f"log-weights: contains NaN: {list(log_weights)}")
    return [v - total for v in shifted]


def _normalized(shifted: FloatArray, given: Floats) -> FloatArray:
    """``shifted − log Σ exp(shifted)`` as a list (numpy over the goals; peak already 0)."""
    total = math.log(float(np.add.reduce(np.exp(shifted))))
    if total != total:
        raise DataError(f"log-weights: contains NaN: {list(given)}")
    out: FloatArray = shifted - total
    return out


def _no_evidence(peak: float, log_likelihood: Floats) -> bool:
    """Whether the joint's ``peak`` is -inf (every goal impossible: the prior stands); raises
    DataError for a NaN or +inf peak."""
    if peak != peak or peak == math.inf:
        raise DataError(
            f"log-likelihood: expected values below +inf and not NaN, got "
            f"{list(log_likelihood)} (an observation contains NaN?)"
        )
    return peak == -math.inf


def sticky_filter_step(
    log_prior: Floats,
    switch_probability: float,
    log_likelihood: Floats,
    log_action: Floats | None = None,
) -> tuple[Floats, bool]:
    """One predict-update cycle of the sticky filter on plain floats.

    Returns ``(log_posterior, updated)`` like :func:`filter_step`; a NaN anywhere raises
    DataError.

    Examples
    --------
    >>> import math
    >>> post, ok = sticky_filter_step([math.log(0.5)] * 2, 0.2, [math.log(0.3), math.log(0.1)])
    >>> ok, [round(math.exp(v), 3) for v in post]
    (True, [0.75, 0.25])
    """
    if len(log_prior) >= VECTOR_MIN_GOALS:
        return _sticky_filter_step_array(log_prior, switch_probability, log_likelihood, log_action)
    predicted = predict_sticky(log_prior, switch_probability)
    if log_action is None:
        joint = [p + lik for p, lik in zip(predicted, log_likelihood, strict=True)]
    else:
        joint = [
            p + lik + a for p, lik, a in zip(predicted, log_likelihood, log_action, strict=True)
        ]
    peak = max(joint)
    if not -math.inf < peak < math.inf and _no_evidence(peak, log_likelihood):
        return list(log_prior), False
    # Subtract the peak first: see _shifted_log_normalize. (Plain loops: a comprehension is
    # a function call of its own, which counts at a few goals.)
    shifted: list[float] = []
    append = shifted.append
    for v in joint:
        append(v - peak)
    total = math.log(math.fsum(map(math.exp, shifted)))
    if total != total:
        raise DataError(
            f"log-likelihood: contains NaN: {list(log_likelihood)} (an observation contains NaN?)"
        )
    posterior: list[float] = []
    append = posterior.append
    for v in shifted:
        append(v - total)
    return posterior, True


def _sticky_filter_step_array(
    log_prior: Floats,
    switch_probability: float,
    log_likelihood: Floats,
    log_action: Floats | None,
) -> tuple[Floats, bool]:
    """:func:`sticky_filter_step` with numpy over the goals (many goals; same arithmetic)."""
    n = len(log_prior)
    stay = 1.0 - switch_probability
    move = switch_probability / (n - 1)
    if move > 0.0 and stay - move > 0.0:  # the usual case, without leaving numpy
        prior = np.asarray(log_prior, dtype=np.float64)
        joint = _predict_sticky_array(prior, math.log(move), math.log(stay - move))
    else:
        joint = np.asarray(predict_sticky(log_prior, switch_probability), dtype=np.float64)
    likelihood = np.asarray(log_likelihood, dtype=np.float64)
    if likelihood.shape != joint.shape:
        raise ValueError(f"log-likelihood: {likelihood.size} values for {joint.size} goals")
    joint += likelihood
    if log_action is not None:
        joint += np.asarray(log_action, dtype=np.float64)
    peak = float(np.maximum.reduce(joint))  # the ufunc's own reduction: no Python layer
    if not -math.inf < peak < math.inf and _no_evidence(peak, log_likelihood):
        return list(log_prior), False
    joint -= peak
    try:
        return _normalized(joint, log_likelihood), True
    except DataError:
        raise DataError(
            f"log-likelihood: contains NaN: {list(log_likelihood)} (an observation contains NaN?)"
        ) from None


def run_sticky_filter(
    log_likelihood: FloatArray,
    switch_probability: float,
    *,
    log_resets: Sequence[FloatArray | None] | None = None,
    log_actions: Sequence[FloatArray | None] | None = None,
    switch_probabilities: Sequence[float] | None = None,
    post_switch_probabilities: Sequence[float] | None = None,
) -> FloatArray:
    """:func:`run_filter` for the sticky transition of Eq. 3, on the fast per-step kernel.

    ``switch_probabilities``, one Δ per step, replaces the constant ``switch_probability``
    (time-based transitions, :func:`boir.filters.models.time_based_switch_probability`);
    ``post_switch_probabilities``, one Δ per step, is a further prediction after each update
    (the second half of a step split around its update).

    Examples
    --------
    >>> import numpy as np
    >>> out = run_sticky_filter(np.log([[0.3, 0.1]]), 0.2)
    >>> np.exp(out).round(3).tolist()
    [[0.75, 0.25]]
    """
    n_steps, n_goals = log_likelihood.shape
    if switch_probabilities is not None and len(switch_probabilities) != n_steps:
        raise ParameterError(
            f"switch_probabilities: expected one per step ({n_steps}), "
            f"got {len(switch_probabilities)}"
        )
    belief = log_uniform(n_goals).tolist()
    rows = log_likelihood.tolist()
    out = np.empty((n_steps, n_goals), dtype=np.float64)
    for t in range(n_steps):
        reset = None if log_resets is None else log_resets[t]
        if reset is not None:
            belief = reset.tolist()
        action = None if log_actions is None else log_actions[t]
        delta = switch_probability if switch_probabilities is None else switch_probabilities[t]
        belief, _ = sticky_filter_step(
            belief, delta, rows[t], None if action is None else action.tolist()
        )
        if post_switch_probabilities is not None:
            belief = predict_sticky(belief, post_switch_probabilities[t])
        out[t] = belief
    return out


# ---- goal sets that change -------------------------------------------------------------------


def add_goal_log_belief(log_belief: Sequence[float]) -> list[float]:
    """The belief after a new goal joins ``N - 1`` others: it enters with ``1/N`` and the others
    are scaled by ``(N - 1)/N``; the new goal is last.

    Examples
    --------
    >>> import math
    >>> [round(math.exp(v), 6) for v in add_goal_log_belief([math.log(0.8), math.log(0.2)])]
    [0.533333, 0.133333, 0.333333]
    """
    n_new = len(log_belief) + 1
    keep = math.log((n_new - 1) / n_new)
    return [v + keep for v in log_belief] + [-math.log(n_new)]


def remove_goal_log_belief(log_belief: Sequence[float], index: int) -> list[float]:
    """The belief after goal ``index`` leaves: its mass is shared out in proportion over the
    rest (renormalised); uniform over the rest if they had no mass at all.

    Examples
    --------
    >>> import math
    >>> b = [math.log(0.5), math.log(0.3), math.log(0.2)]
    >>> [round(math.exp(v), 6) for v in remove_goal_log_belief(b, 0)]
    [0.6, 0.4]
    """
    if isinstance(index, bool) or not 0 <= index < len(log_belief):
        raise ParameterError(f"goal index: expected 0..{len(log_belief) - 1}, got {index!r}")
    rest = [v for k, v in enumerate(log_belief) if k != index]
    if not rest:
        raise ParameterError("cannot remove the only goal")
    if max(rest) == -math.inf:
        return [-math.log(len(rest))] * len(rest)
    out = log_normalize_values(rest)
    return out.tolist() if isinstance(out, np.ndarray) else list(out)
