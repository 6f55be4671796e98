"""The batched engine: every method's filter over many parameter settings × trials at once.

The function forms of :mod:`boir.filters.recognizers` (``boir_log_beliefs`` ...) run one parameter
setting over one trial, step by step on plain floats. A parameter fit or a sweep needs the same
numbers for hundreds of settings over every trial, which this module computes with numpy arrays
of shape ``(S, B, T, N)`` — settings, trials, steps, goals — in natural-log space, looping over
steps only. The arithmetic is the function forms' own, so the two agree to 1e-12 (a property
test checks it over random settings).

Trials of one goal count N form a :class:`TrialBatch`, padded to the longest trial (the padded
steps are masked out of every score); :func:`batch_trials` groups any trials into batches.

A *setting* is one value per parameter of a method, by the names of its parameter object:
``weight_angle``, ``weight_path``, ``angle_max_deg``, ``path_max_m``, ``switch_probability``
(BOIR); the same plus ``activated_belief``, ``threshold_belief`` and ``window_steps`` or
``window_s`` (BOIR-AIRM); ``rate_per_m``, ``switch_probability`` (RBII-1); ``heading_gain``
(ECF, ECF-geometric) — the names, defaults and ranges of the method registry
(:mod:`boir.filters.methods`). Each is a scalar (shared by all settings) or an array of shape (S,);
missing ones take the registry's defaults.

What differs between methods is the log-likelihood of a step, which the registry entry carries
as its batched kernel (:mod:`boir.filters.kernels`); this module is the engine around it (the
sticky prediction, AIRM's action term, the normalisation, the scores). A method registered
without a kernel is run through its function form, setting by setting: the same numbers,
slower.

Examples
--------
>>> import numpy as np
>>> from boir.trial import Observations, Trial
>>> obs = Observations(angle_deg=np.array([[5.0, 90.0]] * 3), path_m=np.array([[2.0, 6.0]] * 3),
...                    euclid_m=np.array([[2.0, 5.0]] * 3))
>>> batch = TrialBatch.from_trials([Trial("1", 1, ("a", "b"), np.arange(3.0), obs, (0,))])
>>> lb = log_beliefs("BOIR", batch, {"switch_probability": [0.1, 0.4]})
>>> lb.shape  # settings, trials, steps, goals
(2, 1, 3, 2)
>>> scores = score_settings("BOIR", batch, {"switch_probability": [0.1, 0.4]})
>>> scores.logloss.shape, bool(scores.logloss[0, 0] < scores.logloss[1, 0])
((2, 1), True)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError
from boir.filters.kernels import BatchKernel, KernelInputs
from boir.filters.methods import Method, get_method, methods
from boir.trial import BoolArray, FloatArray, IntArray, Trial

__all__ = [
    "BATCHED_METHODS",
    "BatchScores",
    "TrialBatch",
    "batch_trials",
    "batched_methods",
    "check_settings",
    "default_settings",
    "earliness_from_correct",
    "kernel_of",
    "log_beliefs",
    "score_settings",
]

_LN10 = math.log(10.0)


def batched_methods() -> tuple[str, ...]:
    """The registered methods with a batched kernel of their own, in registry order (the
    others run through their function form, setting by setting)."""
    return tuple(m.name for m in methods() if m.kernel is not None)


#: The built-in methods with a batched kernel (registry names).
BATCHED_METHODS: tuple[str, ...] = batched_methods()


def default_settings(method: str) -> dict[str, float]:
    """The registry's default parameters of ``method`` (those that are set)."""
    return get_method(method).defaults()


def kernel_of(method: str) -> BatchKernel | None:
    """The batched kernel the registry entry of ``method`` carries (None: the engine runs its
    function form); ParameterError if the registry does not know the method."""
    return get_method(method).kernel


@dataclass(frozen=True)
class TrialBatch:
    """Trials of one goal count as padded arrays (B trials, T = the longest, N goals).

    Attributes
    ----------
    trials : tuple of Trial
        The trials, in batch order.
    angle_deg, path_m, euclid_m : ndarray, shape (B, T, N)
        Observations; padded steps hold 0.
    term_deg : ndarray, shape (B, T, N), or None
        ECF's ``term``, when every trial has it.
    truth : ndarray of int, shape (B, T)
        True goal per step (0 where padded).
    mask : ndarray of bool, shape (B, T)
        True on a trial's own steps.
    time_s : ndarray, shape (B, T)
        Step times (the last time repeated where padded).
    click_goal : ndarray of int, shape (B, T)
        Goal clicked at each step, -1 where none (the latest click of a step wins).
    """

    trials: tuple[Trial, ...]
    angle_deg: FloatArray
    path_m: FloatArray
    euclid_m: FloatArray
    term_deg: FloatArray | None
    truth: IntArray
    mask: BoolArray
    time_s: FloatArray
    click_goal: IntArray
    #: B, T and N, from the observation arrays.
    n_trials: int = field(init=False, repr=False, compare=False)
    n_steps: int = field(init=False, repr=False, compare=False)
    n_goals: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name, size in zip(
            ("n_trials", "n_steps", "n_goals"), self.angle_deg.shape, strict=True
        ):
            object.__setattr__(self, name, int(size))

    @classmethod
    def from_trials(cls, trials: Sequence[Trial]) -> TrialBatch:
        """Pad trials of one goal count into a batch (DataError if the counts differ)."""
        if not trials:
            raise DataError("trials: a batch needs at least one trial")
        n_goals = trials[0].n_goals
        if any(t.n_goals != n_goals for t in trials):
            counts = sorted({t.n_goals for t in trials})
            raise DataError(
                f"trials: a batch needs one goal count, got {counts}; use batch_trials()"
            )
        n_trials, n_steps = len(trials), max(t.n_steps for t in trials)
        shape = (n_trials, n_steps, n_goals)
        angle, path, euclid = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        with_term = all(t.observations.term_deg is not None for t in trials)
        term = np.zeros(shape) if with_term else None
        truth = np.zeros((n_trials, n_steps), dtype=np.int64)
        mask = np.zeros((n_trials, n_steps), dtype=bool)
        time_s = np.zeros((n_trials, n_steps))
        click = np.full((n_trials, n_steps), -1, dtype=np.int64)
        for b, trial in enumerate(trials):
            steps, obs = trial.n_steps, trial.observations
            angle[b, :steps], path[b, :steps], euclid[b, :steps] = (
                obs.angle_deg,
                obs.path_m,
                obs.euclid_m,
            )
            if term is not None:
                assert obs.term_deg is not None
                term[b, :steps] = obs.term_deg
            truth[b, :steps] = trial.truth_per_step
            mask[b, :steps] = True
            time_s[b, :steps] = trial.time_s
            time_s[b, steps:] = trial.time_s[-1]
            for c in trial.clicks:
                click[b, c.step] = c.goal
        return cls(tuple(trials), angle, path, euclid, term, truth, mask, time_s, click)

    @property
    def steps_per_trial(self) -> IntArray:
        """Each trial's own step count, shape (B,)."""
        out: IntArray = self.mask.sum(axis=1).astype(np.int64)
        return out


def batch_trials(trials: Sequence[Trial]) -> list[tuple[list[int], TrialBatch]]:
    """Group trials by goal count: ``[(indices into trials, batch), ...]`` in first-seen order."""
    groups: dict[int, list[int]] = {}
    for i, trial in enumerate(trials):
        groups.setdefault(trial.n_goals, []).append(i)
    return [(idx, TrialBatch.from_trials([trials[i] for i in idx])) for idx in groups.values()]


# ---- settings ---------------------------------------------------------------------------------


def check_settings(method: str, values: Mapping[str, npt.ArrayLike]) -> int:
    """The number of settings in ``values``; ParameterError, as the parameter objects give it,
    for a parameter ``method`` does not have or a value out of its range."""
    return _settings(method, values)[0]


def _settings(
    method: str, values: Mapping[str, npt.ArrayLike]
) -> tuple[int, dict[str, FloatArray]]:
    """The method's parameters as arrays of one common length S, validated by the ranges of
    the registry's parameter specs (ParameterError naming the parameter and value)."""
    params_type = get_method(method).params_type
    specs = {spec.name: spec for spec in params_type.spec()}
    defaults = default_settings(method)
    params_type.check_names(values)
    windows = [n for n in ("window_steps", "window_s") if n in values]
    if len(windows) > 1:
        raise ParameterError(f"{method}: set one of window_steps and window_s, not both")
    arrays: dict[str, FloatArray] = {}
    for name in specs:
        if name in values:
            try:
                arr = np.atleast_1d(np.asarray(values[name], dtype=np.float64))
            except (TypeError, ValueError) as err:
                raise ParameterError(f"{method}.{name}: expected numbers: {err}") from err
            if arr.ndim != 1:
                raise ParameterError(f"{method}.{name}: expected a scalar or a 1-d array")
            arrays[name] = arr
        elif name in defaults and not (name.startswith("window_") and windows):
            arrays[name] = np.array([defaults[name]])
    lengths = {a.shape[0] for a in arrays.values()} - {1}
    if len(lengths) > 1:
        raise ParameterError(f"{method}: setting arrays differ in length: {sorted(lengths)}")
    n = lengths.pop() if lengths else 1
    out = {k: np.broadcast_to(a, (n,)).astype(np.float64) for k, a in arrays.items()}
    for name, arr in out.items():
        spec = specs[name]
        low_ok = arr > spec.low if spec.low_open else arr >= spec.low
        high_ok = arr < spec.high if spec.high_open else arr <= spec.high
        whole = arr == np.round(arr) if spec.integer else True
        bad = ~(np.isfinite(arr) & low_ok & high_ok & whole)
        if bad.any():
            # ParamSpec.check's message, as every entry point gives it.
            raise ParameterError(
                f"{params_type.owner}.{name}: expected {spec.expected}, got {float(arr[bad][0])!r}"
            )
    airm = "threshold_belief" in out and "activated_belief" in out
    if airm and (out["threshold_belief"] > out["activated_belief"]).any():
        # λ decays linearly *down* to tB over the window (Eq. 5).
        raise ParameterError(
            f"{method}.threshold_belief: expected at most activated_belief in every setting"
        )
    return n, out


# ---- the engine --------------------------------------------------------------------------------
# Arrays are goal-major, (N, S, B) per step and (T, N, S, B) per run: reductions over the few
# goals are then elementwise operations between N slices, not N-long reductions per row.


def _kernel_inputs(
    method: Method[Any], batch: TrialBatch, p: Mapping[str, FloatArray], n_settings: int
) -> KernelInputs:
    """What the method's likelihood kernel reads (:mod:`boir.filters.kernels`), built once per
    run: the observations goal-major, the parameters as floats or (1, S, 1) columns."""
    if method.needs_term and batch.term_deg is None:
        raise DataError(f"observations.term_deg: required by {method.name} but missing")

    def col(values: FloatArray) -> FloatArray | float:
        # A parameter shared by every setting stays a scalar, so the operations it takes
        # part in run on the small observation array (the same arithmetic, value for value).
        if (values == values[0]).all():
            return float(values[0])
        out: FloatArray = values[None, :, None]  # (1, S, 1) against (N, 1, B)
        return out

    def obs(values: FloatArray) -> FloatArray:
        out: FloatArray = values.transpose(1, 2, 0)[:, :, None, :].copy()
        return out  # (T, N, 1, B)

    return KernelInputs(
        obs(batch.angle_deg),
        obs(batch.path_m),
        obs(batch.euclid_m),
        None if batch.term_deg is None else obs(batch.term_deg),
        {name: col(values) for name, values in p.items()},
        n_settings=n_settings,
    )


def _function_form_beliefs(
    method: Method[Any], batch: TrialBatch, p: Mapping[str, FloatArray], n_settings: int
) -> FloatArray:
    """The log-beliefs of a method without a batched kernel, (T, N, S, B): its function form
    run setting by setting and trial by trial (padded steps hold the uniform belief)."""
    specs = {spec.name: spec for spec in method.params_type.spec()}
    out = np.full(
        (batch.n_steps, batch.n_goals, n_settings, batch.n_trials),
        -math.log(float(batch.n_goals)),
    )
    for s in range(n_settings):
        values = {
            name: int(arr[s]) if specs[name].integer else float(arr[s]) for name, arr in p.items()
        }
        params = method.params(values)
        for b, trial in enumerate(batch.trials):
            out[: trial.n_steps, :, s, b] = method.log_beliefs(trial, params)
    return out


def _normalize_goals(values: FloatArray) -> FloatArray:
    # bayes._shifted_log_normalize along the goal axis (axis 0 of (N, S, B)): peak first.
    shifted = values - values.max(axis=0)
    out: FloatArray = shifted - np.log(np.sum(np.exp(shifted), axis=0))
    return out


class _Predictor:
    """bayes.predict_sticky for every setting and trial: prior (N, S, B), Δ per setting (S,)."""

    def __init__(self, delta: FloatArray, n_goals: int) -> None:
        stay = 1.0 - delta
        move = delta / (n_goals - 1)
        gain = stay - move
        self.n_goals = n_goals
        with np.errstate(divide="ignore"):
            self.log_move = np.log(move)[None, :, None]
            self.log_gain = np.log(np.where(gain > 0, gain, 1.0))[None, :, None]
            self.log_stay = np.log(stay)
        self.move = move[None, :, None]
        self.gain = gain[None, :, None]
        self.stay_positive = stay > 0.0
        self.identity = move == 0.0
        positive = (gain > 0.0) & ~self.identity
        # log(move + gain·p) in probability space equals log_move ⊕ (log_gain + log p) of the
        # per-step kernel to rounding, as long as move is not itself near underflow.
        self.linear = positive & (move > 1e-250)
        self.logadd = positive & ~self.linear
        self.flat = (gain == 0.0) & ~self.identity
        self.negative = (gain < 0.0) & ~self.identity
        self.all_linear = bool(self.linear.all())

    def __call__(
        self,
        prior: FloatArray,
        out: FloatArray | None = None,
        scaled: tuple[FloatArray, FloatArray] | None = None,
    ) -> FloatArray:
        """``scaled = (e, s)`` gives the prior as probabilities ``e / s`` (the last update's
        exponentials and their sum), which saves computing ``exp(prior)`` again."""
        if self.all_linear:
            # Into ``out`` without temporaries: arrays this size are fresh pages each time.
            target = np.empty_like(prior) if out is None else out
            if scaled is None:
                np.exp(prior, out=target)
                np.multiply(self.gain, target, out=target)
            else:
                np.multiply(scaled[0], self.gain / scaled[1][None], out=target)
            np.add(self.move, target, out=target)
            np.log(target, out=target)
            return target
        out = np.empty_like(prior) if out is None else out
        if self.identity.any():
            out[:, self.identity] = prior[:, self.identity]
        sel = self.linear
        if sel.any():
            out[:, sel] = np.log(self.move[:, sel] + self.gain[:, sel] * np.exp(prior[:, sel]))
        sel = self.logadd
        if sel.any():
            out[:, sel] = np.logaddexp(self.log_move[:, sel], self.log_gain[:, sel] + prior[:, sel])
        sel = self.flat
        if sel.any():
            out[:, sel] = np.broadcast_to(self.log_move[:, sel], prior[:, sel].shape)
        sel = self.negative
        if sel.any():
            # Δ above (N-1)/N: sum the other goals explicitly, as the per-step kernel does.
            sub = prior[:, sel]
            others = np.empty_like(sub)
            for j in range(self.n_goals):
                others[j] = np.logaddexp.reduce(np.delete(sub, j, axis=0), axis=0)
            stay_term = np.where(
                self.stay_positive[sel][None, :, None],
                self.log_stay[sel][None, :, None] + sub,
                -np.inf,
            )
            out[:, sel] = np.logaddexp(stay_term, self.log_move[:, sel] + others)
        return out


def _airm_terms(batch: TrialBatch, p: Mapping[str, FloatArray]) -> tuple[FloatArray, FloatArray]:
    """AIRM's elapsed time since the latest click, (B, T) (NaN before any click), and the
    clicked goal then, as float (B, T); the unit follows the setting's window."""
    in_seconds = "window_s" in p
    elapsed = np.full(batch.mask.shape, np.nan)
    goal = np.full(batch.mask.shape, -1.0)
    for b in range(batch.n_trials):
        current, start = -1, 0.0
        for t in np.flatnonzero(batch.mask[b]):
            now = float(batch.time_s[b, t]) if in_seconds else float(t)
            if batch.click_goal[b, t] >= 0:
                current, start = int(batch.click_goal[b, t]), now
            if current >= 0:
                elapsed[b, t] = now - start
                goal[b, t] = current
    return elapsed, goal


def _run(
    method: str,
    batch: TrialBatch,
    p: Mapping[str, FloatArray],
    n_settings: int,
    visit: Callable[[int, FloatArray], None],
) -> None:
    """Run the filter; ``visit(t, log_belief)`` sees each step's posterior, (N, S, B)."""
    registered = get_method(method)
    kernel = registered.kernel
    if kernel is None:
        beliefs = _function_form_beliefs(registered, batch, p, n_settings)
        for t in range(batch.n_steps):
            visit(t, beliefs[t])
        return
    inputs = _kernel_inputs(registered, batch, p, n_settings)
    n_goals = batch.n_goals
    if not kernel.recursive:
        for t in range(batch.n_steps):
            visit(t, _normalize_goals(kernel.likelihood(inputs, t)))
        return
    if n_goals < 2:
        raise DataError(f"trials: expected at least 2 goals, got {n_goals}")
    airm = kernel.airm
    predict = _Predictor(p["switch_probability"], n_goals)
    if airm:
        lam = p["activated_belief"][:, None]  # (S, 1)
        t_b = p["threshold_belief"][:, None]
        span = (p["window_s"] if "window_s" in p else p["window_steps"])[:, None]
        log_lam = np.log(lam)[None]  # (1, S, 1)
        log_rest = np.log((1.0 - lam) / (n_goals - 1))[None]
        elapsed, clicked = _airm_terms(batch, p)
        rate = (lam - t_b) / span  # Eq. 5
    goals = np.arange(n_goals)[:, None, None]  # (N, 1, 1)
    belief = np.full((n_goals, n_settings, batch.n_trials), -math.log(float(n_goals)))
    joint = np.empty_like(belief)  # the two swap roles each step
    expo = np.empty_like(belief)
    peak = np.empty((n_settings, batch.n_trials))
    total = np.empty((n_settings, batch.n_trials))
    scaled: tuple[FloatArray, FloatArray] | None = None  # the prior as expo / total
    for t in range(batch.n_steps):
        if airm:
            clicks = batch.click_goal[:, t]
            reset = clicks >= 0
            if reset.any():
                # AIRM relabels the prior at a click (section III-C).
                hit = goals == clicks[reset][None, None, :]  # (N, 1, b)
                belief[:, :, reset] = np.where(hit, log_lam, log_rest)
                scaled = None
        predict(belief, joint, scaled)
        if airm:
            tau = elapsed[:, t]  # (B,)
            with np.errstate(invalid="ignore"):
                active = (tau[None, :] >= 0.0) & (tau[None, :] < span)  # (S, B)
            if active.any():
                a_y = lam - rate * np.where(np.isnan(tau), 0.0, tau)[None, :]  # Eq. 4, (S, B)
                hit = goals == clicked[:, t][None, None, :]  # (N, 1, B)
                with np.errstate(divide="ignore", invalid="ignore"):
                    action = np.where(
                        hit, np.log(a_y)[None], np.log((1.0 - a_y) / (n_goals - 1))[None]
                    )
                joint += np.where(active[None], action, 0.0)
        joint += kernel.likelihood(inputs, t)
        np.max(joint, axis=0, out=peak)
        dead = np.isneginf(peak)  # every goal has zero evidence: keep the belief
        if dead.any():
            with np.errstate(invalid="ignore", divide="ignore"):
                shifted = joint - np.where(dead, 0.0, peak)
                posterior = shifted - np.log(np.sum(np.exp(shifted), axis=0))
            joint[...] = np.where(dead[None], belief, posterior)
            scaled = None
        else:
            # The posterior, in place: (joint - peak) - log(sum(exp(joint - peak))).
            np.subtract(joint, peak, out=joint)
            np.exp(joint, out=expo)
            np.sum(expo, axis=0, out=total)
            np.log(total, out=peak)
            np.subtract(joint, peak, out=joint)
            scaled = (expo, total)
        belief, joint = joint, belief
        visit(t, belief)


def log_beliefs(
    method: str, batch: TrialBatch, settings: Mapping[str, npt.ArrayLike] | None = None
) -> FloatArray:
    """Log-posterior of ``method`` for every setting, trial and step: shape (S, B, T, N).

    Equal to the method's function form (``boir_log_beliefs`` ...) run setting by setting and
    trial by trial, to 1e-12. Rows of padded steps are filled but meaningless.

    Parameters
    ----------
    method : str
        A registered method (``BOIR``, ``BOIR-AIRM``, ``RBII-1`` ...).
    batch : TrialBatch
    settings : mapping, optional
        Parameter name -> scalar or (S,) array (see the module docstring).

    Raises
    ------
    ParameterError
        For an unknown method or parameter, or a value out of range.
    """
    n_settings, p = _settings(method, settings or {})
    out = np.empty((batch.n_steps, batch.n_goals, n_settings, batch.n_trials))

    def keep(t: int, belief: FloatArray) -> None:
        out[t] = belief

    _run(method, batch, p, n_settings, keep)
    return np.ascontiguousarray(out.transpose(2, 3, 0, 1))


# ---- scores ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BatchScores:
    """Per setting and trial: the metrics of :mod:`boir.scoring.metrics`, shapes (S, B).

    Attributes
    ----------
    logloss : ndarray
        Mean over the trial's steps of ``-log10 P(true goal)``.
    accuracy : ndarray
        Percentage of steps whose most probable goal (first on ties) is the true goal.
    earliness : ndarray
        Mean settle fraction of the trial's segments (see :func:`earliness_from_correct`).
        Accuracy and earliness are NaN where :func:`score_settings` was told to skip them.
    nll_sum : ndarray
        Sum over the trial's steps of ``-log10 P(true goal)`` (for step-weighted means).
    n_steps : ndarray of int, shape (B,)
    """

    logloss: FloatArray
    accuracy: FloatArray
    earliness: FloatArray
    nll_sum: FloatArray
    n_steps: IntArray


def earliness_from_correct(correct: BoolArray, batch: TrialBatch) -> FloatArray:
    """Each trial's earliness from whether the most probable goal was right, (S, B, T) → (S, B).

    A segment runs from one intent change to the next (the change step belongs to the new
    goal). Its settle step is the first from which the prediction is right at every step to
    the segment's end; the settle fraction is ``(t[settle] - t[start]) / (t_end - t[start])``
    with ``t_end`` the next segment's first time or, for the last segment, the last step's time
    plus the trial's median step period. A segment wrong at its last step has fraction 1. The
    trial's earliness is the mean over its segments.
    """
    n_settings = correct.shape[0]
    out = np.zeros((n_settings, batch.n_trials))
    for b, trial in enumerate(batch.trials):
        # Segments where the true goal changes (as metrics.settle_segments): a recorded change
        # to the goal already held does not start one.
        truth = trial.truth_per_step
        changes = [int(i) + 1 for i in np.flatnonzero(truth[1:] != truth[:-1])]
        starts = [0, *changes]
        ends = [*changes, trial.n_steps]
        times = trial.time_s
        period = float(np.median(np.diff(times))) if trial.n_steps > 1 else 0.0
        total = np.zeros(n_settings)
        for start, end in zip(starts, ends, strict=True):
            t_end = float(times[end]) if end < trial.n_steps else float(times[-1]) + period
            span = t_end - float(times[start])
            seg = correct[:, b, start:end]  # (S, L)
            wrong = ~seg
            length = end - start
            # Index of the last wrong step (-1 if none): settle right after it.
            last_wrong = length - 1 - np.argmax(wrong[:, ::-1], axis=1)
            last_wrong = np.where(wrong.any(axis=1), last_wrong, -1)
            settle = start + last_wrong + 1
            settled = seg[:, -1]
            settle_t = times[np.minimum(settle, trial.n_steps - 1)]
            fraction = (settle_t - float(times[start])) / span if span > 0 else np.zeros(n_settings)
            total += np.where(settled, np.clip(fraction, 0.0, 1.0), 1.0)
        out[:, b] = total / len(starts)
    return out


class _Tally:
    """Accumulates one chunk's scores as the filter runs."""

    def __init__(
        self,
        batch: TrialBatch,
        nll_sum: FloatArray,
        correct: BoolArray,
        trial_index: IntArray,
        with_correct: bool = True,
    ) -> None:
        self.with_correct = with_correct
        self.batch, self.nll_sum, self.correct, self.trial_index = (
            batch,
            nll_sum,
            correct,
            trial_index,
        )
        # lower[t, j, 0, b]: goal j has a lower index than trial b's true goal at step t.
        goals = np.arange(batch.n_goals)[None, :, None, None]
        self.lower = goals < batch.truth.T[:, None, None, :]
        shape = nll_sum.shape
        n_settings, n_trials = shape
        # Where belief[truth[b, t], s, b] lies in a flattened (N, S, B): truth · S·B + offset.
        self.offset = np.arange(n_settings)[:, None] * n_trials + np.arange(n_trials)[None, :]
        self.stride = n_settings * n_trials
        self.flat_true = np.empty(shape, dtype=np.int64)
        self.log_p_true, self.step_nll, self.peak = (np.empty(shape) for _ in range(3))

    def __call__(self, t: int, belief: FloatArray) -> None:
        log_p_true = self.log_p_true
        # belief[truth[b], s, b] for every (s, b), gathered by flat index.
        np.add(self.offset, self.batch.truth[:, t][None, :] * self.stride, out=self.flat_true)
        np.take(belief.reshape(-1), self.flat_true, out=log_p_true)
        mask = self.batch.mask[:, t]
        # As metrics.logloss: a log-probability above 0 (rounding) counts as 0.
        np.minimum(log_p_true, 0.0, out=self.step_nll)
        if mask.all():
            self.nll_sum -= self.step_nll
        else:
            self.nll_sum -= np.where(mask[None], self.step_nll, 0.0)
        # The most probable goal, the first on ties (as np.argmax and Trace.estimate), is the
        # true one: it reaches the peak and no lower-indexed goal does (cheaper than argmax
        # over the short goal axis).
        if not self.with_correct:
            return
        np.max(belief, axis=0, out=self.peak)
        lower_tie = ((belief == self.peak) & self.lower[t]).any(axis=0)
        self.correct[t] = (log_p_true == self.peak) & ~lower_tie & mask[None]


def score_settings(
    method: str,
    batch: TrialBatch,
    settings: Mapping[str, npt.ArrayLike] | None = None,
    *,
    chunk_size: int = 1024,
    with_earliness: bool = True,
    with_accuracy: bool = True,
) -> BatchScores:
    """Log-loss, accuracy and earliness of every setting on every trial of ``batch``.

    Without ``with_accuracy`` and ``with_earliness`` only the log-loss is computed (what a fit
    needs) and the other two are NaN.

    The scores are accumulated step by step, never holding all beliefs; settings run
    ``chunk_size`` at a time to bound memory (S·B·N floats per step, S·B·T flags per chunk).
    """
    n_settings, p = _settings(method, settings or {})
    size = max(1, int(chunk_size))
    steps = batch.steps_per_trial
    nll = np.empty((n_settings, batch.n_trials))
    acc = np.empty((n_settings, batch.n_trials))
    early = np.zeros((n_settings, batch.n_trials))
    trial_index = np.arange(batch.n_trials)
    for lo in range(0, n_settings, size):
        part = {k: v[lo : lo + size] for k, v in p.items()}
        count = min(size, n_settings - lo)
        nll_sum = np.zeros((count, batch.n_trials))
        correct = np.zeros((batch.n_steps, count, batch.n_trials), dtype=bool)

        tally = _Tally(batch, nll_sum, correct, trial_index, with_accuracy or with_earliness)
        _run(method, batch, part, count, tally)
        nll[lo : lo + count] = nll_sum / _LN10
        acc[lo : lo + count] = (
            100.0 * correct.sum(axis=0) / steps[None] if with_accuracy else np.nan
        )
        if with_earliness:
            early[lo : lo + count] = earliness_from_correct(correct.transpose(1, 2, 0), batch)
        else:
            early[lo : lo + count] = np.nan
    return BatchScores(
        logloss=nll / steps[None] + 0.0,
        accuracy=acc,
        earliness=early,
        nll_sum=nll,
        n_steps=steps,
    )
