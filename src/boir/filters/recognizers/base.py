"""What every recogniser shares: the :class:`Recognizer` protocol, step checks, the
recursive filter's step in plain floats, time-based transitions, and running a whole trial."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from boir.errors import DataError, ParameterError
from boir.filters.bayes import (
    add_goal_log_belief,
    log_normalize_values,
    log_uniform,
    predict_sticky,
    remove_goal_log_belief,
    run_sticky_filter,
    sticky_filter_step,
)
from boir.filters.models import (
    airm_action,
    airm_log_prior,
    check_probability,
    sticky_transition,
    time_based_switch_probability,
)
from boir.filters.params import (
    PAPER_AIRM_WINDOW_STEPS,
    AIRMParams,
    TimeBasedParams,
)
from boir.trial import FloatArray, Floats, StepObservation, Trace, Trial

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


@runtime_checkable
class FastStepper(Protocol):
    """A recogniser with a step on plain lists of floats: the streaming fast path
    (:class:`boir.stream.StreamingRecognizer` uses it with an observer's ``values``)."""

    def step_values(
        self,
        angle_deg: Floats,
        path_m: Floats,
        euclid_m: Floats,
        term_deg: Floats | None = None,
        *,
        click: int | None = None,
        time_s: float | None = None,
    ) -> Floats:
        """:meth:`Recognizer.step` on one value per goal; returns the log-belief."""
        ...


@runtime_checkable
class GoalSetChanger(Protocol):
    """A recogniser whose goal set may change while it runs (goals join last, leave by index)."""

    #: The fewest goals it works with.
    min_goals: int

    def add_goal(self) -> None:
        """A goal joins the set, last, with probability ``1/N_new``."""
        ...

    def remove_goal(self, index: int) -> None:
        """Goal ``index`` leaves the set; its mass is renormalised over the rest."""
        ...


@runtime_checkable
class Timed(Protocol):
    """A recogniser that takes time-based transitions and evidence (every filtered one)."""

    def use_timing(self, timing: TimeBasedParams | None) -> None:
        """Switch time-based transitions and evidence on (or off with None)."""
        ...


@runtime_checkable
class ReportsUpdate(Protocol):
    """A recogniser that says whether its last step used its observation (False when every
    goal was unreachable and the belief was carried over)."""

    last_step_updated: bool


def min_goals_of(recognizer: Recognizer) -> int:
    """The fewest goals ``recognizer`` works with (2 unless it changes goal sets and says so)."""
    return int(recognizer.min_goals) if isinstance(recognizer, GoalSetChanger) else 2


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


def _per_goal(values: Floats, n_goals: int) -> Floats:
    if len(values) != n_goals:
        raise DataError(f"observation: expected {n_goals} values per goal, got {len(values)}")
    return values


def _has_nan(values: Floats) -> bool:
    # numpy over the goals for an array (the many-goals path), a plain loop for a list
    if isinstance(values, np.ndarray):
        return bool(np.isnan(values).any())
    return any(v != v for v in values)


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
    _log_belief: Floats
    _step_time: float | None = None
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

    #: The fewest goals the recogniser works with.
    min_goals = 2

    def add_goal(self) -> None:
        """A goal joins the set, last: it enters with ``1/N_new``, the others are scaled by
        ``(N_new - 1)/N_new`` (:func:`boir.filters.bayes.add_goal_log_belief`)."""
        if self._n == 0:
            raise ParameterError("add_goal: call reset(n_goals) first")
        self._log_belief = add_goal_log_belief(_as_list(self._log_belief))
        self._n += 1

    def remove_goal(self, index: int) -> None:
        """Goal ``index`` leaves the set; its mass is renormalised over the rest
        (:func:`boir.filters.bayes.remove_goal_log_belief`). At least :attr:`min_goals` must
        remain."""
        if self._n == 0:
            raise ParameterError("remove_goal: call reset(n_goals) first")
        if self._n - 1 < self.min_goals:
            raise ParameterError(
                f"remove_goal: {self.name} needs at least {self.min_goals} goals; "
                f"{self._n} are left"
            )
        self._log_belief = remove_goal_log_belief(_as_list(self._log_belief), index)
        self._n -= 1

    @property
    def name(self) -> str:
        raise NotImplementedError

    def step_values(
        self,
        angle_deg: Floats,
        path_m: Floats,
        euclid_m: Floats,
        term_deg: Floats | None = None,
        *,
        click: int | None = None,
        time_s: float | None = None,
    ) -> Floats:
        """:meth:`step` on plain lists of floats (the streaming fast path); returns the
        log-belief as a list. The lists must hold one value per goal."""
        # The step's time, for the time-based option (_Recursive._log_values).
        self._step_time = time_s
        if self._n == 0:
            self.reset(len(angle_deg))
        if click is not None:
            _check_click(click, self._n)
        log_action = self._airm_step(click, time_s)
        values = self._log_values(angle_deg, path_m, euclid_m, term_deg)
        self._log_belief = self._next_log_belief(values, log_action)
        return self._log_belief

    def _airm_step(self, click: int | None, time_s: float | None) -> Floats | None:
        """AIRM's log action term of this step, after any prior reset (None: no action term)."""
        return None

    def _log_values(
        self, angle_deg: Floats, path_m: Floats, euclid_m: Floats, term_deg: Floats | None
    ) -> Floats:
        """The step's log-likelihood (or log-confidence), one value per goal."""
        raise NotImplementedError

    def _next_log_belief(self, values: Floats, log_action: Floats | None) -> Floats:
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


def _timed_evidence(
    previous: Sequence[float] | None, current: Sequence[float], scale: float
) -> list[float]:
    """The evidence of one time-based step: ``scale`` times the mean log-likelihood of the
    interval's two ends (the trapezoid rule; the current value alone at the first step or
    where the previous one was zero). A zero likelihood now (-inf, an unreachable goal) stays
    zero whatever the weight."""
    out = []
    for i, v in enumerate(current):
        if v == -np.inf:
            out.append(-np.inf)
            continue
        u = v if previous is None or previous[i] == -np.inf else 0.5 * (previous[i] + v)
        out.append(u * scale)
    return out


def _as_list(values: Floats) -> list[float]:
    return values.tolist() if isinstance(values, np.ndarray) else list(values)


class _Recursive(_ListStepper):
    """Shared state of the recursive recognisers: belief, transition, AIRM's clock."""

    _has_progress = False  # CTG's progress term (_Progress)
    _half_switch = 0.0

    def __init__(
        self,
        switch_probability: float,
        airm: AIRMParams | None,
        timing: TimeBasedParams | None = None,
    ) -> None:
        self._switch = check_probability(switch_probability, "switch_probability")
        self._airm = airm
        if timing is not None and not isinstance(timing, TimeBasedParams):
            raise ParameterError(
                f"timing: expected TimeBasedParams or None, got {type(timing).__name__}"
            )
        self.timing = timing
        self._last_time: float | None = None
        self._last_state: list[float] | None = None
        self._n = 0
        self._log_belief: Floats = []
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
        self._last_time = None
        self._last_state = None
        self.last_step_updated = True

    def _log_progress(self, path_m: list[float]) -> list[float] | None:
        """Evidence that is not a state but a change (CTG's progress); None for none."""
        return None

    def use_timing(self, timing: TimeBasedParams | None) -> None:
        """Switch time-based transitions and evidence on (or off with None), before the first
        step."""
        if timing is not None and not isinstance(timing, TimeBasedParams):
            raise ParameterError(
                f"timing: expected TimeBasedParams or None, got {type(timing).__name__}"
            )
        self.timing = timing

    def add_goal(self) -> None:
        super().add_goal()
        if self._last_state is not None:
            self._last_state.append(-np.inf)  # no previous evidence for the new goal

    def remove_goal(self, index: int) -> None:
        super().remove_goal(index)
        if self._last_state is not None:
            del self._last_state[index]
        if self._click_goal is not None:
            if self._click_goal == index:
                self._click_goal = None  # the clicked goal is gone: AIRM's window ends
            elif self._click_goal > index:
                self._click_goal -= 1

    def _timed(self, likelihood: list[float], time_s: float | None) -> tuple[float, list[float]]:
        """Δ for half of this step and the evidence weighted by ``dt / τ`` (time-based option).

        The step's transition is split in two halves around the update and the evidence is the
        mean of the log-likelihood at both ends of the interval (Strang splitting with the
        trapezoid rule, :func:`_timed_evidence`): beliefs then follow the continuous-time filter
        to second order in dt, whatever the pose rate.
        """
        assert self.timing is not None
        if time_s is None:
            raise ParameterError("time_s: required by time-based transitions (timing=...)")
        t = float(time_s)
        if not np.isfinite(t):
            raise ParameterError(f"time_s: expected a finite number of seconds, got {time_s!r}")
        dt = 0.0 if self._last_time is None else t - self._last_time
        if dt < 0.0:
            raise ParameterError(
                f"time_s={t}: earlier than the previous step ({self._last_time} s)"
            )
        self._last_time = t
        half = time_based_switch_probability(
            self._n, 0.5 * dt, switch_rate_per_s=self.timing.switch_rate_per_s
        )
        weighted = _timed_evidence(self._last_state, likelihood, dt / self.timing.evidence_time_s)
        self._last_state = list(likelihood)
        return half, weighted

    def _log_likelihood(self, angle_deg: Floats, path_m: Floats, euclid_m: Floats) -> Floats:
        raise NotImplementedError

    def _airm_step(self, click: int | None, time_s: float | None) -> Floats | None:
        airm = self._airm
        if airm is None:
            return None
        if (
            time_s is None  # first: a stream always gives the time
            and airm.in_seconds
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
        log_action = _airm_log_action(airm, self._n, self._click_goal, elapsed)
        self._click_steps += 1
        return None if log_action is None else log_action.tolist()

    def _log_values(
        self, angle_deg: Floats, path_m: Floats, euclid_m: Floats, term_deg: Floats | None
    ) -> Floats:
        values = _per_goal(self._log_likelihood(angle_deg, path_m, euclid_m), self._n)
        if self.timing is None and not self._has_progress:
            return values
        likelihood = _as_list(values)
        if self.timing is not None:
            self._half_switch, likelihood = self._timed(likelihood, self._step_time)
        progress = self._log_progress(_as_list(path_m))
        if progress is not None:
            likelihood = [a + b for a, b in zip(likelihood, progress, strict=True)]
        return likelihood

    def _next_log_belief(self, values: Floats, log_action: Floats | None) -> Floats:
        switch = self._switch if self.timing is None else self._half_switch
        log_belief, self.last_step_updated = sticky_filter_step(
            self._log_belief, switch, values, log_action
        )
        if self.timing is not None:
            # The second half of the step's transition (see _timed).
            log_belief = predict_sticky(log_belief, switch)
        return log_belief


def run(recognizer: Recognizer, trial: Trial) -> Trace:
    """Run a recogniser over a trial, step by step; clicks and times as the trial has them.

    On a trial whose goal set changes (``trial.goal_events``) the recogniser sees only the goals
    present, which join and leave it by its ``add_goal`` / ``remove_goal``; the trace holds
    probability 0 (log ``-inf``) for the goals absent at a step.
    """
    if trial.goal_events:
        return _run_with_goal_events(recognizer, trial)
    recognizer.reset(trial.n_goals)
    clicks = trial.click_goal_per_step
    out = np.empty((trial.n_steps, trial.n_goals), dtype=np.float64)
    for t in range(trial.n_steps):
        recognizer.step(trial.observations.at(t), click=clicks[t], time_s=float(trial.time_s[t]))
        out[t] = recognizer.log_belief
    return Trace(method=recognizer.name, log_belief=out)


def _run_with_goal_events(recognizer: Recognizer, trial: Trial) -> Trace:
    if not isinstance(recognizer, GoalSetChanger):
        raise ParameterError(
            f"method {recognizer.name}: cannot change its goal set (trial {trial.trial} of "
            f"scenario {trial.scenario} has goal events)"
        )
    present = trial.present_per_step
    obs = trial.observations
    clicks = trial.click_goal_per_step
    # order[k]: the trial's index of the recogniser's goal k (new goals join last).
    order = [int(k) for k in np.flatnonzero(present[0])]
    recognizer.reset(len(order))
    out = np.full((trial.n_steps, trial.n_goals), -np.inf, dtype=np.float64)
    for t in range(trial.n_steps):
        now = present[t]
        leaving = [k for k in order if not now[k]]
        joining = [j for j in np.flatnonzero(now).tolist() if j not in order]
        # Removals first; additions first only where the removals would leave fewer goals than
        # the recogniser needs (a set replaced by one that shares fewer than two goals).
        enough = len(order) - len(leaving) >= recognizer.min_goals
        for k in leaving if enough else ():
            recognizer.remove_goal(order.index(k))
            order.remove(k)
        for j in joining:
            recognizer.add_goal()
            order.append(j)
        for k in () if enough else leaving:
            recognizer.remove_goal(order.index(k))
            order.remove(k)
        step = StepObservation(
            angle_deg=obs.angle_deg[t, order],
            path_m=obs.path_m[t, order],
            euclid_m=obs.euclid_m[t, order],
            term_deg=None if obs.term_deg is None else obs.term_deg[t, order],
        )
        click = clicks[t]
        recognizer.step(
            step,
            click=None if click is None else order.index(click),
            time_s=float(trial.time_s[t]),
        )
        out[t, order] = recognizer.log_belief
    return Trace(method=recognizer.name, log_belief=out)


def _airm_log_action(
    airm: AIRMParams, n_goals: int, goal: int, elapsed: float
) -> FloatArray | None:
    """AIRM's action term (Eq. 4 and 5) ``elapsed`` after a click on ``goal``, as a natural
    log; None outside the window (``elapsed`` in the window's unit)."""
    action = airm_action(
        n_goals,
        goal,
        elapsed,
        window=airm.window,
        activated_belief=airm.activated_belief,
        threshold_belief=airm.threshold_belief,
    )
    return None if action is None else np.log(action)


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
            actions[t] = _airm_log_action(airm, n_goals, goal, now - start)
    return resets, actions


def _run_timed_filter(
    log_lik: FloatArray,
    n_goals: int,
    switch_probability: float,
    timing: TimeBasedParams | None,
    time_s: FloatArray | None,
    log_resets: list[FloatArray | None] | None = None,
    log_actions: list[FloatArray | None] | None = None,
) -> FloatArray:
    """The sticky filter of the recursive function forms, with the time-based option applied."""
    sticky_transition(n_goals, switch_probability=switch_probability)  # validates
    log_lik, halves = _apply_timing(log_lik, n_goals, timing, time_s)
    return run_sticky_filter(
        log_lik,
        switch_probability,
        log_resets=log_resets,
        log_actions=log_actions,
        switch_probabilities=halves,
        post_switch_probabilities=halves,
    )


def _apply_timing(
    log_lik: FloatArray, n_goals: int, timing: TimeBasedParams | None, time_s: FloatArray | None
) -> tuple[FloatArray, list[float] | None]:
    """Δ for each half step and the weighted evidence of the time-based option (see
    :meth:`_Recursive._timed`)."""
    if timing is None:
        return log_lik, None
    n_steps = len(log_lik)
    if time_s is None or len(time_s) != n_steps:
        raise ParameterError("time_s: one time per step is required by time-based transitions")
    t = np.asarray(time_s, dtype=np.float64)
    dt = np.diff(t, prepend=t[:1]) if n_steps else t
    if not np.all(np.isfinite(dt)) or np.any(dt < 0):
        raise ParameterError("time_s: expected finite, non-decreasing times")
    halves = [
        time_based_switch_probability(n_goals, 0.5 * d, switch_rate_per_s=timing.switch_rate_per_s)
        for d in dt.tolist()
    ]
    scale = (dt / timing.evidence_time_s).tolist()
    rows = log_lik.tolist()
    weighted = np.array(
        [_timed_evidence(rows[i - 1] if i else None, rows[i], scale[i]) for i in range(n_steps)],
        dtype=np.float64,
    ).reshape(log_lik.shape)
    return weighted, halves


def _normalize_rows(log_conf: FloatArray) -> FloatArray:
    # The plain-float normaliser of the class form, row by row: both forms give the same bits.
    if not len(log_conf):
        return log_conf
    return np.array([log_normalize_values(row) for row in log_conf.tolist()], dtype=np.float64)
