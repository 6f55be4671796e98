"""Intent recognisers: BOIR (with or without AIRM) and the paper's baselines.

Each recogniser comes twice, and the two forms agree (a test runs them side by side):

* a class with one protocol, :class:`Recognizer` — ``reset(n_goals)``, then
  ``step(observation, click=..., time_s=...)`` returning the posterior — for streaming use;
* a function over a whole trial's arrays (``boir_log_beliefs`` ...) returning the
  log-posterior of every step, for batch evaluation.

Which recognisers exist, under which names and with which parameters, is the registry's
business (:mod:`boir.methods`); the parameter objects are in :mod:`boir.params`.

Examples
--------
>>> import numpy as np
>>> from boir.trial import StepObservation
>>> boir = BOIR()
>>> boir.reset(2)
>>> obs = StepObservation(angle_deg=np.array([5.0, 120.0]), path_m=np.array([3.0, 4.0]),
...                       euclid_m=np.array([3.0, 4.0]))
>>> belief = boir.step(obs)
>>> int(np.argmax(belief)), round(float(belief.sum()), 12)
(0, 1.0)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from boir.bayes import (
    log_normalize_values,
    log_uniform,
    run_sticky_filter,
    sticky_filter_step,
)
from boir.errors import DataError, ParameterError
from boir.models import (
    airm_log_action,
    airm_log_prior,
    boir_log_likelihood,
    boir_log_likelihood_values,
    check_probability,
    distance_log_likelihood,
    distance_log_likelihood_values,
    ecf_geometric_log_confidence,
    ecf_geometric_log_confidence_values,
    ecf_log_confidence,
    ecf_log_confidence_values,
    sticky_transition,
)
from boir.params import PAPER_AIRM_WINDOW_STEPS, AIRMParams, BOIRParams
from boir.trial import FloatArray, Observations, StepObservation, Trace, Trial

__all__ = [
    "BOIR",
    "ECF",
    "PAPER_AIRM",
    "RBII1",
    "AIRMParams",
    "BOIRParams",
    "ECFGeometric",
    "Recognizer",
    "airm_schedule",
    "boir_log_beliefs",
    "ecf_geometric_log_beliefs",
    "ecf_log_beliefs",
    "rbii1_log_beliefs",
    "run",
]

_Floats = list[float]  # one plain float per goal: the streaming fast path avoids numpy

#: The paper's AIRM, window counted in steps as in its evaluation of the authors' recordings.
PAPER_AIRM = AIRMParams(window_steps=PAPER_AIRM_WINDOW_STEPS)


@runtime_checkable
class Recognizer(Protocol):
    """What every recogniser offers: a recursive (or memoryless) belief over N goals."""

    @property
    def name(self) -> str:
        """Registry name, as used in tables."""
        ...

    @property
    def log_belief(self) -> FloatArray:
        """Natural log of the current belief, shape (N,)."""
        ...

    def reset(self, n_goals: int) -> None:
        """Forget everything and start from the uniform prior over ``n_goals`` goals."""
        ...

    def step(
        self, observation: StepObservation, *, click: int | None = None, time_s: float | None = None
    ) -> FloatArray:
        """Take one step's observation (and a click, if any); return the posterior (N,)."""
        ...


def _check_observation(obs: StepObservation, n_goals: int, need_term: bool = False) -> None:
    # Shapes only, and cheaply (this runs at every streaming step): NaN is caught by the filter
    # kernel at no extra cost.
    shape = (n_goals,)
    if (
        obs.angle_deg.shape == shape
        and obs.path_m.shape == shape
        and obs.euclid_m.shape == shape
        and (not need_term or (obs.term_deg is not None and obs.term_deg.shape == shape))
    ):
        return
    for name in ("angle_deg", "path_m", "euclid_m") + (("term_deg",) if need_term else ()):
        arr = getattr(obs, name)
        if arr is None:
            raise DataError(f"observation.{name}: required by this recogniser but missing")
        if arr.shape != shape:
            raise DataError(f"observation.{name}: expected shape ({n_goals},), got {arr.shape}")


def _per_goal(values: _Floats, n_goals: int) -> _Floats:
    if len(values) != n_goals:
        raise DataError(f"observation: expected {n_goals} values per goal, got {len(values)}")
    return values


def _check_click(click: object, n_goals: int) -> None:
    if (
        isinstance(click, bool)
        or not isinstance(click, (int, np.integer))
        or not (0 <= click < n_goals)
    ):
        raise ParameterError(f"click: expected a goal index in 0..{n_goals - 1}, got {click!r}")


class _ListStepper:
    """What every built-in recogniser shares: the belief kept as a list of log-probabilities,
    :meth:`step` as the array form of :meth:`step_values` (the plain-float kernel), and that
    kernel's order: AIRM's action term (:meth:`_airm_step`), the per-goal log values
    (:meth:`_log_values`), the new log-belief (:meth:`_next_log_belief`)."""

    _need_term = False
    _n = 0
    _log_belief: list[float]
    last_step_updated = True

    @property
    def log_belief(self) -> FloatArray:
        return np.array(self._log_belief, dtype=np.float64)

    @property
    def belief(self) -> FloatArray:
        """Current belief (probabilities), shape (N,)."""
        return np.exp(self.log_belief)

    def reset(self, n_goals: int) -> None:
        raise NotImplementedError

    def step_values(
        self,
        angle_deg: list[float],
        path_m: list[float],
        euclid_m: list[float],
        term_deg: list[float] | None = None,
        *,
        click: int | None = None,
        time_s: float | None = None,
    ) -> list[float]:
        """:meth:`step` on plain lists of floats (the streaming fast path); returns the
        log-belief as a list. The lists must hold one value per goal."""
        if self._n == 0:
            self.reset(len(angle_deg))
        if click is not None:
            _check_click(click, self._n)
        log_action = self._airm_step(click, time_s)
        values = self._log_values(angle_deg, path_m, euclid_m, term_deg)
        self._log_belief = self._next_log_belief(values, log_action)
        return self._log_belief

    def _airm_step(self, click: int | None, time_s: float | None) -> _Floats | None:
        """AIRM's log action term of this step, after any prior reset (None: no action term)."""
        return None

    def _log_values(
        self, angle_deg: _Floats, path_m: _Floats, euclid_m: _Floats, term_deg: _Floats | None
    ) -> _Floats:
        """The step's log-likelihood (or log-confidence), one value per goal."""
        raise NotImplementedError

    def _next_log_belief(self, values: _Floats, log_action: _Floats | None) -> _Floats:
        """The new log-belief from the step's values and action term."""
        raise NotImplementedError

    def step(
        self, observation: StepObservation, *, click: int | None = None, time_s: float | None = None
    ) -> FloatArray:
        if self._n == 0:
            self.reset(observation.n_goals)
        _check_observation(observation, self._n, self._need_term)
        log_belief = self.step_values(
            observation.angle_deg.tolist(),
            observation.path_m.tolist(),
            observation.euclid_m.tolist(),
            None if observation.term_deg is None else observation.term_deg.tolist(),
            click=click,
            time_s=time_s,
        )
        return np.exp(np.array(log_belief, dtype=np.float64))


class _Recursive(_ListStepper):
    """Shared state of the recursive recognisers: belief, transition, AIRM's clock."""

    def __init__(self, switch_probability: float, airm: AIRMParams | None) -> None:
        self._switch = check_probability(switch_probability, "switch_probability")
        self._airm = airm
        self._n = 0
        self._log_belief: list[float] = []
        self._click_goal: int | None = None
        self._click_steps = 0
        self._click_time = 0.0
        self.last_step_updated = True

    def reset(self, n_goals: int) -> None:
        sticky_transition(n_goals, switch_probability=self._switch)  # validates n_goals
        self._n = int(n_goals)
        self._log_belief = log_uniform(self._n).tolist()
        self._click_goal = None
        self._click_steps = 0
        self._click_time = 0.0
        self.last_step_updated = True

    def _log_likelihood(
        self, angle_deg: list[float], path_m: list[float], euclid_m: list[float]
    ) -> list[float]:
        raise NotImplementedError

    def _airm_step(self, click: int | None, time_s: float | None) -> _Floats | None:
        airm = self._airm
        if airm is None:
            return None
        if (
            airm.in_seconds
            and time_s is None
            and (click is not None or self._click_goal is not None)
        ):
            # Only a click and its window need the clock; AIRM without them is BOIR.
            raise ParameterError("time_s: required when the AIRM window is in seconds")
        if click is not None:
            # AIRM relabels the prior at the click (section III-C, docs/methods.md §4.2).
            self._log_belief = airm_log_prior(
                self._n, click, activated_belief=airm.activated_belief
            ).tolist()
            self._click_goal = click
            self._click_steps = 0
            self._click_time = float(time_s) if time_s is not None else 0.0
        if self._click_goal is None:
            return None
        elapsed = (
            float(time_s) - self._click_time
            if airm.in_seconds and time_s is not None
            else float(self._click_steps)
        )
        if elapsed >= airm.window:
            self._click_goal = None  # the window is over: no action term (Eq. 4)
            return None
        log_action = airm_log_action(
            self._n,
            self._click_goal,
            elapsed,
            window=airm.window,
            activated_belief=airm.activated_belief,
            threshold_belief=airm.threshold_belief,
        )
        self._click_steps += 1
        return None if log_action is None else log_action.tolist()

    def _log_values(
        self, angle_deg: _Floats, path_m: _Floats, euclid_m: _Floats, term_deg: _Floats | None
    ) -> _Floats:
        return _per_goal(self._log_likelihood(angle_deg, path_m, euclid_m), self._n)

    def _next_log_belief(self, values: _Floats, log_action: _Floats | None) -> _Floats:
        log_belief, self.last_step_updated = sticky_filter_step(
            self._log_belief, self._switch, values, log_action
        )
        return log_belief


class BOIR(_Recursive):
    """Bayesian Operator Intent Recognition: angle and path length, sticky transition, AIRM.

    Parameters
    ----------
    params : BOIRParams
        Observation and transition parameters (paper defaults).
    airm : AIRMParams or None
        The action model; ``None`` for plain BOIR (clicks are then ignored).
    """

    def __init__(self, params: BOIRParams | None = None, airm: AIRMParams | None = None) -> None:
        self.params = params or BOIRParams()
        super().__init__(self.params.switch_probability, airm)

    @property
    def name(self) -> str:
        return "BOIR" if self._airm is None else "BOIR-AIRM"

    def _log_likelihood(
        self, angle_deg: list[float], path_m: list[float], euclid_m: list[float]
    ) -> list[float]:
        p = self.params
        return boir_log_likelihood_values(
            angle_deg,
            path_m,
            weight_angle=p.weight_angle,
            weight_path=p.weight_path,
            angle_max_deg=p.angle_max_deg,
            path_max_m=p.path_max_m,
        )


class RBII1(_Recursive):
    """Recursive Bayesian intent inference, observation scheme 1 (Jain & Argall).

    The same recursive filter as BOIR with ``L_i = exp(-k d_i)`` on the Euclidean distance.

    Parameters
    ----------
    rate_per_m : float
        k, per metre; the paper's values per scenario are in
        :data:`boir.methods.RBII1_PAPER_RATE_PER_M`.
    switch_probability : float
        Δ of the sticky transition (0.2).
    """

    def __init__(self, rate_per_m: float = 5.5, switch_probability: float = 0.2) -> None:
        distance_log_likelihood(0.0, rate_per_m=rate_per_m)
        self.rate_per_m = float(rate_per_m)
        super().__init__(switch_probability, None)

    @property
    def name(self) -> str:
        return "RBII-1"

    def _log_likelihood(
        self, angle_deg: list[float], path_m: list[float], euclid_m: list[float]
    ) -> list[float]:
        return distance_log_likelihood_values(euclid_m, rate_per_m=self.rate_per_m)


class _Memoryless(_ListStepper):
    """Shared state of ECF-style recognisers: a confidence normalised over goals each step."""

    def __init__(self, heading_gain: float = 10.0) -> None:
        ecf_log_confidence(0.0, 0.0, heading_gain=heading_gain)
        self.heading_gain = float(heading_gain)
        self._n = 0
        self._log_belief = []
        self.last_step_updated = True

    def reset(self, n_goals: int) -> None:
        sticky_transition(n_goals)  # validates n_goals (an integer >= 2)
        self._n = int(n_goals)
        self._log_belief = log_uniform(self._n).tolist()

    def _log_confidence(
        self, angle_deg: list[float], euclid_m: list[float], term_deg: list[float] | None
    ) -> list[float]:
        raise NotImplementedError

    def _log_values(
        self, angle_deg: _Floats, path_m: _Floats, euclid_m: _Floats, term_deg: _Floats | None
    ) -> _Floats:
        if self._need_term and term_deg is None:
            raise DataError("observation.term_deg: required by this recogniser but missing")
        confidence = _per_goal(self._log_confidence(angle_deg, euclid_m, term_deg), self._n)
        if any(c != c for c in confidence):
            for name, values in (
                ("euclid_m", euclid_m),
                ("angle_deg", angle_deg),
                ("term_deg", term_deg or []),
            ):
                if any(v != v for v in values):
                    raise DataError(f"observation.{name}: contains NaN")
        return confidence

    def _next_log_belief(self, values: _Floats, log_action: _Floats | None) -> _Floats:
        return log_normalize_values(values)


class ECF(_Memoryless):
    """Exponential confidence function (after Carlson & Demiris), as the authors computed it.

    ``P_i ∝ exp(-d_i) · exp(k·term_i/180 - k)`` with the authors' ``term`` (docs/methods.md §4.4);
    memoryless, normalised over goals at each step.
    """

    _need_term = True

    @property
    def name(self) -> str:
        return "ECF"

    def _log_confidence(
        self, angle_deg: list[float], euclid_m: list[float], term_deg: list[float] | None
    ) -> list[float]:
        assert term_deg is not None
        return ecf_log_confidence_values(euclid_m, term_deg, heading_gain=self.heading_gain)


class ECFGeometric(_Memoryless):
    """ECF with the heading factor taken from the angle: ``exp(-d_i)·exp(-k·angle_i/180)``."""

    @property
    def name(self) -> str:
        return "ECF-geometric"

    def _log_confidence(
        self, angle_deg: list[float], euclid_m: list[float], term_deg: list[float] | None
    ) -> list[float]:
        return ecf_geometric_log_confidence_values(
            euclid_m, angle_deg, heading_gain=self.heading_gain
        )


def run(recognizer: Recognizer, trial: Trial) -> Trace:
    """Run a recogniser over a trial, step by step; clicks and times as the trial has them."""
    recognizer.reset(trial.n_goals)
    clicks = trial.click_goal_per_step
    out = np.empty((trial.n_steps, trial.n_goals), dtype=np.float64)
    for t in range(trial.n_steps):
        recognizer.step(trial.observations.at(t), click=clicks[t], time_s=float(trial.time_s[t]))
        out[t] = recognizer.log_belief
    return Trace(method=recognizer.name, log_belief=out)


# ---- function forms -------------------------------------------------------------------------


def airm_schedule(
    click_goal_per_step: Sequence[int | None],
    n_goals: int,
    airm: AIRMParams,
    time_s: FloatArray | None = None,
) -> tuple[list[FloatArray | None], list[FloatArray | None]]:
    """AIRM's per-step prior resets and action terms (log space), for the filter runners.

    A click replaces the running belief by AIRM's prior and starts the action window; a newer
    click replaces an older one (the most recent click wins).
    """
    n_steps = len(click_goal_per_step)
    if airm.in_seconds and (time_s is None or len(time_s) != n_steps):
        raise ParameterError(
            "time_s: one time per step is required when the AIRM window is in seconds"
        )
    resets: list[FloatArray | None] = [None] * n_steps
    actions: list[FloatArray | None] = [None] * n_steps
    goal: int | None = None
    start = 0.0
    for t, click in enumerate(click_goal_per_step):
        now = float(time_s[t]) if airm.in_seconds and time_s is not None else float(t)
        if click is not None:
            resets[t] = airm_log_prior(n_goals, click, activated_belief=airm.activated_belief)
            goal, start = click, now
        if goal is not None:
            actions[t] = airm_log_action(
                n_goals,
                goal,
                now - start,
                window=airm.window,
                activated_belief=airm.activated_belief,
                threshold_belief=airm.threshold_belief,
            )
    return resets, actions


def boir_log_beliefs(
    observations: Observations,
    click_goal_per_step: Sequence[int | None] | None = None,
    *,
    params: BOIRParams | None = None,
    airm: AIRMParams | None = None,
    time_s: FloatArray | None = None,
) -> FloatArray:
    """BOIR (or BOIR-AIRM when ``airm`` is given) over a whole trial; log-posterior (T, N)."""
    p = params or BOIRParams()
    log_lik = boir_log_likelihood(
        observations.angle_deg,
        observations.path_m,
        weight_angle=p.weight_angle,
        weight_path=p.weight_path,
        angle_max_deg=p.angle_max_deg,
        path_max_m=p.path_max_m,
    )
    resets = actions = None
    if airm is not None:
        clicks = click_goal_per_step or [None] * observations.n_steps
        resets, actions = airm_schedule(clicks, observations.n_goals, airm, time_s)
    sticky_transition(observations.n_goals, switch_probability=p.switch_probability)
    return run_sticky_filter(log_lik, p.switch_probability, log_resets=resets, log_actions=actions)


def rbii1_log_beliefs(
    observations: Observations, *, rate_per_m: float = 5.5, switch_probability: float = 0.2
) -> FloatArray:
    """RBII-1 over a whole trial; log-posterior (T, N)."""
    log_lik = distance_log_likelihood(observations.euclid_m, rate_per_m=rate_per_m)
    sticky_transition(observations.n_goals, switch_probability=switch_probability)  # validates
    return run_sticky_filter(log_lik, switch_probability)


def _normalize_rows(log_conf: FloatArray) -> FloatArray:
    # The plain-float normaliser of the class form, row by row: both forms give the same bits.
    if not len(log_conf):
        return log_conf
    return np.array([log_normalize_values(row) for row in log_conf.tolist()], dtype=np.float64)


def ecf_log_beliefs(observations: Observations, *, heading_gain: float = 10.0) -> FloatArray:
    """ECF as published over a whole trial (needs ``term_deg``); log-belief (T, N)."""
    if observations.term_deg is None:
        raise DataError("observations.term_deg: required by ECF but missing")
    return _normalize_rows(
        ecf_log_confidence(observations.euclid_m, observations.term_deg, heading_gain=heading_gain)
    )


def ecf_geometric_log_beliefs(
    observations: Observations, *, heading_gain: float = 10.0
) -> FloatArray:
    """ECF-geometric over a whole trial; log-belief (T, N)."""
    return _normalize_rows(
        ecf_geometric_log_confidence(
            observations.euclid_m, observations.angle_deg, heading_gain=heading_gain
        )
    )
