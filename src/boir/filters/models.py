"""The three models of BOIR, and the likelihoods of the baselines, as pure functions.

Equation numbers refer to Panagopoulos et al., "A Bayesian-Based Approach to Human Operator
Intent Recognition in Remote Mobile Robot Navigation", IEEE SMC 2021 (Eq. 1 the posterior,
Eq. 3 the transition, Eq. 4 AIRM, Eq. 5 its rate). Details the paper leaves out follow
docs/methods.md §4 (how Table I was really computed).

Every function works in natural-log space and on arrays of any leading shape whose last axis is
the goal axis, so a whole trial ``(T, N)`` is as easy as one step ``(N,)``.

Conventions
-----------
* Transition matrices are indexed ``transition[i, j] = P(goal_t = j | goal_{t-1} = i)``: rows
  are "from", columns "to", rows sum to 1, and prediction is ``prior @ transition``.
* Angles are in degrees (0..180), lengths in metres.

Examples
--------
>>> import numpy as np
>>> sticky_transition(3, switch_probability=0.2).round(2).tolist()
[[0.8, 0.1, 0.1], [0.1, 0.8, 0.1], [0.1, 0.1, 0.8]]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from itertools import repeat
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import ParameterError
from boir.trial import VECTOR_MIN_GOALS, FloatArray, Floats

__all__ = [
    "airm_action",
    "airm_log_prior",
    "boir_log_likelihood",
    "boir_log_likelihood_values",
    "check_probability",
    "distance_log_likelihood",
    "distance_log_likelihood_values",
    "ecf_geometric_log_confidence",
    "ecf_geometric_log_confidence_values",
    "ecf_log_confidence",
    "ecf_log_confidence_values",
    "progress_log_likelihood",
    "progress_log_likelihood_values",
    "progress_m",
    "sticky_transition",
    "time_based_switch_probability",
]


def check_probability(
    value: float, name: str, *, open_low: bool = False, open_high: bool = False
) -> float:
    """Return ``value`` as float if it is a probability, else raise ParameterError."""
    v = float(value)
    low_ok = v > 0.0 if open_low else v >= 0.0
    high_ok = v < 1.0 if open_high else v <= 1.0
    if not (math.isfinite(v) and low_ok and high_ok):
        lo = "(0" if open_low else "[0"
        hi = "1)" if open_high else "1]"
        raise ParameterError(f"{name}: expected a probability in {lo}, {hi}, got {value!r}")
    return v


def _positive(value: float, name: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ParameterError(f"{name}: expected a positive finite number, got {value!r}")
    return v


def boir_log_likelihood(
    angle_deg: npt.ArrayLike,
    path_m: npt.ArrayLike,
    *,
    weight_angle: float = 0.6,
    weight_path: float = 0.4,
    angle_max_deg: float = 180.0,
    path_max_m: float = 25.0,
) -> FloatArray:
    """Log of BOIR's observation model (Eq. 1, first term; section III-A).

    ``L_i = exp(-(angle_i / angle_max) / w_angle) * exp(-(path_i / path_max) / w_path)``.
    The paper's "min-max normalisation" is division by fixed maxima (docs/methods.md §4.1). An
    infinite path (unreachable goal) gives ``-inf``: zero likelihood.

    Parameters
    ----------
    angle_deg : array_like, shape (..., N)
        Unsigned bearing of each goal in the robot frame, degrees.
    path_m : array_like, shape (..., N)
        Planner path length to each goal, metres.
    weight_angle, weight_path : float
        The scaling parameters w_phi and w_l (0.6 and 0.4 in the paper); positive.
    angle_max_deg, path_max_m : float
        Normalisation maxima (180 degrees and 25 m in the authors' code).

    Returns
    -------
    ndarray
        ``log L``, the same shape as the inputs.

    Examples
    --------
    >>> round(float(boir_log_likelihood(90.0, 5.0)), 6)  # -(0.5/0.6) - (0.2/0.4)
    -1.333333
    """
    w_a = _positive(weight_angle, "weight_angle")
    w_p = _positive(weight_path, "weight_path")
    a_max = _positive(angle_max_deg, "angle_max_deg")
    p_max = _positive(path_max_m, "path_max_m")
    angle = np.asarray(angle_deg, dtype=np.float64)
    path = np.asarray(path_m, dtype=np.float64)
    out: FloatArray = _boir_term(angle, path, a_max, w_a, p_max, w_p)
    return out


def _boir_term(angle: Any, path: Any, a_max: float, w_a: float, p_max: float, w_p: float) -> Any:
    # The one expression of BOIR's observation model, for arrays and plain floats alike:
    # -(angle / a_max) / w_a - (path / p_max) / w_p, with the sign moved onto the weight (the
    # same number: IEEE division is sign-symmetric), one operation fewer per array.
    return (angle / a_max) / -w_a - (path / p_max) / w_p


def _per_goal(term: Any, first: Floats, second: Floats, *params: float) -> Floats:
    """``term(first_i, second_i, *params)`` for every goal i, as a list of floats.

    From :data:`boir.trial.VECTOR_MIN_GOALS` goals on, one numpy evaluation of the same
    expression over the goals; below it a plain-float loop. Lengths must agree.
    """
    if len(first) >= VECTOR_MIN_GOALS:
        a = np.asarray(first, dtype=np.float64)
        b = np.asarray(second, dtype=np.float64)
        if a.shape != b.shape:
            raise ValueError(f"per-goal values: lengths {a.shape} and {b.shape} differ")
        out: FloatArray = term(a, b, *params)
        return out
    if len(first) != len(second):
        raise ValueError(f"per-goal values: lengths {len(first)} and {len(second)} differ")
    # map with the parameters repeated: no argument tuple built per goal
    return list(map(term, first, second, *map(repeat, params)))


def boir_log_likelihood_values(
    angle_deg: Floats,
    path_m: Floats,
    *,
    weight_angle: float,
    weight_path: float,
    angle_max_deg: float,
    path_max_m: float,
) -> Floats:
    """:func:`boir_log_likelihood` on plain floats, for per-step loops.

    The parameters are not validated here (build a :class:`boir.filters.params.BOIRParams`, which
    validates them once); the numbers are those of :func:`boir_log_likelihood`.

    Examples
    --------
    >>> boir_log_likelihood_values([0.0], [5.0], weight_angle=0.6, weight_path=0.4,
    ...                            angle_max_deg=180.0, path_max_m=25.0)
    [-0.5]
    """
    return _per_goal(
        _boir_term, angle_deg, path_m, angle_max_deg, weight_angle, path_max_m, weight_path
    )


def distance_log_likelihood(euclid_m: npt.ArrayLike, *, rate_per_m: float) -> FloatArray:
    """Log of RBII-1's observation model: ``L_i = exp(-k d_i)`` with d unnormalised, metres.

    After Jain & Argall's recursive Bayesian intent inference, observation scheme one; the
    authors used k = 5.5 (S1, S2), 10 (S3) and 9 (S4) per metre.

    Examples
    --------
    >>> distance_log_likelihood([1.0, 2.0], rate_per_m=5.5).tolist()
    [-5.5, -11.0]
    """
    k = _positive(rate_per_m, "rate_per_m")
    out: FloatArray = _distance_term(np.asarray(euclid_m, dtype=np.float64), k)
    return out


def _distance_term(distance: Any, rate: float) -> Any:
    # The one expression of RBII-1's observation model, for arrays and plain floats alike.
    return -rate * distance


def distance_log_likelihood_values(euclid_m: Floats, *, rate_per_m: float) -> Floats:
    """:func:`distance_log_likelihood` on plain floats (parameters not validated here).

    Examples
    --------
    >>> distance_log_likelihood_values([1.0, 2.0], rate_per_m=5.5)
    [-5.5, -11.0]
    """
    if len(euclid_m) >= VECTOR_MIN_GOALS:
        out: FloatArray = _distance_term(np.asarray(euclid_m, dtype=np.float64), rate_per_m)
        return out
    return [_distance_term(d, rate_per_m) for d in euclid_m]


def ecf_log_confidence(
    euclid_m: npt.ArrayLike, term_deg: npt.ArrayLike, *, heading_gain: float = 10.0
) -> FloatArray:
    """Log of ECF's unnormalised confidence, as the authors computed it.

    ``C_i = exp(-d_i) * exp(k * term_i / 180 - k)`` with the recorded ``term``
    (docs/methods.md §1: ``term = 180 - |rot - angle|``, which equals the heading error only where
    ``rot <= min angle``).

    Examples
    --------
    >>> float(ecf_log_confidence(2.0, 180.0))
    -2.0
    >>> ecf_log_confidence_values([2.0], [180.0], heading_gain=10.0)  # the plain-float form
    [-2.0]
    """
    return _confidence(_ecf_term, euclid_m, term_deg, heading_gain)


def _confidence(
    expression: Callable[[Any, Any, float], Any],
    euclid_m: npt.ArrayLike,
    heading_deg: npt.ArrayLike,
    heading_gain: float,
) -> FloatArray:
    # The array form of both ECF confidences: validate the gain, then the one expression.
    k = _positive(heading_gain, "heading_gain")
    d = np.asarray(euclid_m, dtype=np.float64)
    heading = np.asarray(heading_deg, dtype=np.float64)
    out: FloatArray = expression(d, heading, k)
    return out


def _ecf_term(distance: Any, term: Any, gain: float) -> Any:
    # The one expression of ECF's confidence, for arrays and plain floats alike.
    return -distance + gain * term / 180.0 - gain


def ecf_log_confidence_values(euclid_m: Floats, term_deg: Floats, *, heading_gain: float) -> Floats:
    """:func:`ecf_log_confidence` on plain floats (parameters not validated; example there)."""
    return _per_goal(_ecf_term, euclid_m, term_deg, heading_gain)


def ecf_geometric_log_confidence(
    euclid_m: npt.ArrayLike, angle_deg: npt.ArrayLike, *, heading_gain: float = 10.0
) -> FloatArray:
    """Log of ECF with the heading factor taken from the angle: ``exp(-d) * exp(-k angle/180)``.

    Examples
    --------
    >>> float(ecf_geometric_log_confidence(1.0, 90.0))
    -6.0
    >>> ecf_geometric_log_confidence_values([1.0], [90.0], heading_gain=10.0)  # plain floats
    [-6.0]
    """
    return _confidence(_ecf_geometric_term, euclid_m, angle_deg, heading_gain)


def _ecf_geometric_term(distance: Any, angle: Any, gain: float) -> Any:
    # The one expression of ECF-geometric's confidence, for arrays and plain floats alike.
    return -distance - gain * angle / 180.0


def ecf_geometric_log_confidence_values(
    euclid_m: Floats, angle_deg: Floats, *, heading_gain: float
) -> Floats:
    """:func:`ecf_geometric_log_confidence` on plain floats (not validated; example there)."""
    return _per_goal(_ecf_geometric_term, euclid_m, angle_deg, heading_gain)


def sticky_transition(n_goals: int, *, switch_probability: float = 0.2) -> FloatArray:
    """The transition model of Eq. 3: stay with ``1 - Δ``, switch to each other goal ``Δ/(N-1)``.

    Returns ``transition[i, j] = P(goal_t = j | goal_{t-1} = i)``; rows sum to 1.

    Examples
    --------
    >>> sticky_transition(2, switch_probability=0.2).tolist()
    [[0.8, 0.2], [0.2, 0.8]]
    """
    n = _goal_count(n_goals)
    delta = check_probability(switch_probability, "switch_probability")
    out = np.full((n, n), delta / (n - 1), dtype=np.float64)
    np.fill_diagonal(out, 1.0 - delta)
    return out


def _goal_count(n_goals: int) -> int:
    if isinstance(n_goals, bool) or int(n_goals) != n_goals or n_goals < 2:
        raise ParameterError(f"n_goals: expected an integer >= 2, got {n_goals!r}")
    return int(n_goals)


def _check_selected(selected: int, n: int) -> int:
    if isinstance(selected, bool) or int(selected) != selected or not 0 <= selected < n:
        raise ParameterError(f"selected goal: expected an index in 0..{n - 1}, got {selected!r}")
    return int(selected)


def airm_log_prior(n_goals: int, selected: int, *, activated_belief: float = 0.95) -> FloatArray:
    """The prior AIRM puts in place of the running belief at a click (section III-C).

    ``[λ for the selected goal, (1 - λ)/(N - 1) for the others]``, in log space.

    Examples
    --------
    >>> import numpy as np
    >>> np.exp(airm_log_prior(3, 0, activated_belief=0.9)).round(3).tolist()
    [0.9, 0.05, 0.05]
    """
    n = _goal_count(n_goals)
    y = _check_selected(selected, n)
    lam = check_probability(activated_belief, "activated_belief", open_low=True, open_high=True)
    out = np.full(n, np.log((1.0 - lam) / (n - 1)), dtype=np.float64)
    out[y] = np.log(lam)
    return out


def airm_action(
    n_goals: int,
    selected: int,
    elapsed: float,
    *,
    window: float,
    activated_belief: float = 0.95,
    threshold_belief: float = 0.35,
) -> FloatArray | None:
    """AIRM's action vector (Eq. 4 and 5), or ``None`` outside its window.

    For ``0 <= elapsed < window``: ``a_y = λ - R·elapsed`` with ``R = (λ - tB)/window`` for the
    selected goal y, and ``(1 - a_y)/(N - 1)`` for each other goal. ``elapsed`` and ``window``
    share one unit, steps or seconds. Outside the window the action term is 1 (no effect),
    returned as ``None``.

    Examples
    --------
    >>> airm_action(3, 1, 5, window=10, activated_belief=0.95, threshold_belief=0.35).round(3)
    array([0.175, 0.65 , 0.175])
    >>> airm_action(3, 1, 10, window=10) is None
    True
    """
    n = _goal_count(n_goals)
    y = _check_selected(selected, n)
    lam = check_probability(activated_belief, "activated_belief", open_low=True, open_high=True)
    t_b = check_probability(threshold_belief, "threshold_belief", open_low=True, open_high=True)
    if t_b > lam:
        raise ParameterError(
            f"threshold_belief: expected at most activated_belief ({lam}), got {threshold_belief!r}"
        )
    span = _positive(window, "window")
    tau = float(elapsed)
    if not math.isfinite(tau):
        raise ParameterError(f"elapsed: expected a finite number, got {elapsed!r}")
    if not 0.0 <= tau < span:
        return None
    rate = (lam - t_b) / span  # Eq. 5
    a_y = lam - rate * tau  # Eq. 4
    out = np.full(n, (1.0 - a_y) / (n - 1), dtype=np.float64)
    out[y] = a_y
    return out


# ---- beyond the paper: progress along the cost-to-go, time-based transitions ---------------


def _progress_term(previous_m: float | None, path_m: float, rate_per_m: float) -> float:
    # The one expression of the progress evidence, per goal. An unreachable goal (infinite
    # path) has zero likelihood, as in BOIR's model; a goal that has just become reachable, and
    # every goal at the first step, has no progress yet (0).
    if path_m == math.inf:
        return -math.inf
    if previous_m is None or previous_m == math.inf:
        return 0.0
    return rate_per_m * (previous_m - path_m)


def progress_m(path_m: npt.ArrayLike) -> FloatArray:
    """Progress along each goal's path length, ``l_g(t-1) - l_g(t)`` metres, for a whole trial.

    The first row is 0 (no progress yet); a step from an infinite path (unreachable) to a
    finite one is 0, a step to an infinite path is ``-inf``.

    Parameters
    ----------
    path_m : array_like, shape (T, N)
        Path length to each goal at each step, metres.

    Returns
    -------
    ndarray, shape (T, N)

    Examples
    --------
    >>> progress_m([[5.0, 4.0], [4.0, 4.5], [2.5, 5.0]]).tolist()
    [[0.0, 0.0], [1.0, -0.5], [1.5, -0.5]]
    """
    path = np.asarray(path_m, dtype=np.float64)
    if path.ndim != 2:
        raise ParameterError(f"path_m: expected shape (T, N), got {path.shape}")
    out = np.zeros_like(path)
    if len(path) > 1:
        prev, cur = path[:-1], path[1:]
        with np.errstate(invalid="ignore"):
            step = np.where(np.isinf(prev), 0.0, prev - cur)
        out[1:] = np.where(np.isinf(cur), -np.inf, step)
    if len(path):
        out[0] = np.where(np.isinf(path[0]), -np.inf, 0.0)
    return out


def progress_log_likelihood(path_m: npt.ArrayLike, *, rate_per_m: float) -> FloatArray:
    """Log of the cost-to-go progress model over a trial: ``β · (l_g(t-1) - l_g(t))``.

    Goal inference from progress along the cost-to-go (Dragan & Srinivasa, "Formalizing
    assistive teleoperation", RSS 2012; Ziebart et al., "Planning-based prediction for
    pedestrians", IROS 2009): ``P(g | ξ) ∝ exp(-β (cost so far + V_g(now) - V_g(start)))``.
    With the path length as the cost and the cost so far common to every goal, the per-step
    factor is ``exp(β (V_g(t-1) - V_g(t)))``: the metres gained towards g. Run recursively,
    the steps add up to ``β (V_g(start) - V_g(now))``, counted once, however often the pose is
    sampled.

    Parameters
    ----------
    path_m : array_like, shape (T, N)
        Path length to each goal, metres.
    rate_per_m : float
        β, per metre; positive.

    Examples
    --------
    >>> progress_log_likelihood([[5.0, 4.0], [4.0, 4.5]], rate_per_m=2.0).tolist()
    [[0.0, 0.0], [2.0, -1.0]]
    """
    beta = _positive(rate_per_m, "rate_per_m")
    return beta * progress_m(path_m)


def progress_log_likelihood_values(
    previous_path_m: Sequence[float] | None, path_m: Sequence[float], *, rate_per_m: float
) -> list[float]:
    """One step of :func:`progress_log_likelihood` on plain floats (parameters not validated).

    ``previous_path_m`` is None at the first step (no progress yet).

    Examples
    --------
    >>> progress_log_likelihood_values([5.0, 4.0], [4.0, 4.5], rate_per_m=2.0)
    [2.0, -1.0]
    >>> progress_log_likelihood_values(None, [4.0, math.inf], rate_per_m=2.0)
    [0.0, -inf]
    """
    if previous_path_m is None:
        return [_progress_term(None, p, rate_per_m) for p in path_m]
    return [_progress_term(q, p, rate_per_m) for q, p in zip(previous_path_m, path_m, strict=True)]


def time_based_switch_probability(n_goals: int, dt_s: float, *, switch_rate_per_s: float) -> float:
    """Δ for a step of ``dt_s`` seconds from a switch rate ``h`` per second.

    ``Δ = (1 - 1/N) (1 - exp(-h dt))``: the sticky transition of Eq. 3 as the jump chain of
    a continuous-time process that re-draws the goal uniformly at rate h. Two steps of dt
    compose exactly into one of 2 dt, so the prediction does not depend on how often poses
    arrive; dt = 0 gives Δ = 0 (the identity).

    Examples
    --------
    >>> round(time_based_switch_probability(2, 1.0, switch_rate_per_s=math.log(2.0)), 12)
    0.25
    >>> time_based_switch_probability(3, 0.0, switch_rate_per_s=1.0)
    0.0
    """
    n = _goal_count(n_goals)
    h = float(switch_rate_per_s)
    if not (math.isfinite(h) and h >= 0.0):
        raise ParameterError(
            f"switch_rate_per_s: expected a non-negative rate per second, got {switch_rate_per_s!r}"
        )
    dt = float(dt_s)
    if not (math.isfinite(dt) and dt >= 0.0):
        raise ParameterError(f"dt_s: expected a non-negative time step, got {dt_s!r}")
    return (1.0 - 1.0 / n) * -math.expm1(-h * dt)
