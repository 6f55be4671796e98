"""Per-trial metrics: accuracy, log-loss and the paper's rounding.

The definitions follow docs/methods.md §5. The accuracy of a trial is the percentage of its
steps whose estimate equals the true goal. The log-loss of a trial is the mean over its steps of
``-log10 P(true goal)``. It is computed from the natural-log belief, never clipped, and never
exponentiated first: RBII-1's ``P(true)`` falls to 1e-73 and below.

For ``--paper-rounding`` the paper rounded each trial's accuracy to a whole percent and each
trial's log-loss to 2 decimals, both half up, before every aggregate. :func:`paper_rounded` does
that to a :class:`TrialScore`. The functions in :mod:`boir.scoring.stats` take the scores as given,
so the caller rounds first.

Examples
--------
>>> import numpy as np
>>> from boir.trial import Trace
>>> trace = Trace("BOIR", np.log([[0.9, 0.1], [0.4, 0.6], [0.5, 0.5]]))
>>> s = score(trace, [0, 0, 1], scenario="1", trial=1)
>>> round(s.accuracy, 4), round(s.logloss, 4)
(33.3333, 0.2482)
>>> paper_rounded(s).accuracy, paper_rounded(s).logloss
(33.0, 0.25)
"""

from __future__ import annotations

import dataclasses
import decimal
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError, TruthError
from boir.trial import FloatArray, IntArray, Trace

__all__ = [
    "NORMALISATION_TOLERANCE",
    "Segment",
    "SegmentRow",
    "TrialScore",
    "accuracy",
    "earliness",
    "logloss",
    "paper_round_accuracy",
    "paper_round_logloss",
    "paper_rounded",
    "round_half_up",
    "score",
    "score_trial",
    "settle_segments",
    "switches",
]

NORMALISATION_TOLERANCE = 1e-6
"""How far ``logsumexp`` of a belief row may be from 0 before :func:`logloss` rejects it."""

_LN10 = math.log(10.0)


def _row_logsumexp(log_values: FloatArray) -> FloatArray:
    """``log(sum(exp(row)))`` of each row, shifted by the row's maximum (no overflow).

    A row of only ``-inf`` gives ``-inf``; a row with ``+inf`` or NaN gives NaN or ``+inf``,
    which the caller's normalisation check rejects.
    """
    peak = np.max(log_values, axis=1, keepdims=True)
    shift = np.where(np.isfinite(peak), peak, 0.0)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        total = np.log(np.sum(np.exp(log_values - shift), axis=1))
    out: FloatArray = total + shift[:, 0]
    return out


def _goal_indices(values: npt.ArrayLike, name: str) -> IntArray:
    """A non-empty 1-d array of integer goal indices, or DataError."""
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError) as err:
        raise DataError(f"{name}: expected a 1-d array of goal indices, got {values!r}") from err
    if arr.ndim != 1:
        raise DataError(f"{name}: expected a 1-d array of goal indices, got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise DataError(f"{name}: is empty; a trial needs at least one step")
    if arr.dtype.kind not in "iu":
        raise DataError(f"{name}: expected integer goal indices, got dtype {arr.dtype}")
    return arr.astype(np.int64)


def accuracy(estimate: npt.ArrayLike, truth: npt.ArrayLike) -> float:
    """Percentage of steps at which the estimated goal is the true goal.

    Parameters
    ----------
    estimate : array_like of int, shape (T,)
        The estimated goal index at each step (e.g. :attr:`boir.trial.Trace.estimate`).
    truth : array_like of int, shape (T,)
        The true goal index at each step (e.g. :attr:`boir.trial.Trial.truth_per_step`).

    Returns
    -------
    float
        Accuracy in percent, in ``[0, 100]``.

    Raises
    ------
    DataError
        If either array is empty, not 1-d, not of integer dtype, or the shapes differ.

    Examples
    --------
    >>> accuracy([0, 1, 1, 2], [0, 1, 2, 2])
    75.0
    """
    est = _goal_indices(estimate, "estimate")
    tru = _goal_indices(truth, "truth")
    if est.shape != tru.shape:
        raise DataError(f"estimate has {est.shape[0]} steps but truth has {tru.shape[0]}")
    return 100.0 * float(np.count_nonzero(est == tru)) / float(est.shape[0])


def logloss(log_belief: npt.ArrayLike, truth: npt.ArrayLike) -> float:
    """Mean over steps of ``-log10 P(true goal)``, from natural-log beliefs, unclipped.

    Each step contributes ``-log_belief[t, truth[t]] / ln 10``; nothing is exponentiated, so
    probabilities far below the smallest float (log-belief of -1e4, say) are scored exactly.

    Parameters
    ----------
    log_belief : array_like of float, shape (T, N)
        Natural log of the posterior over goals at each step (e.g.
        :attr:`boir.trial.Trace.log_belief`). Each row must be normalised: ``logsumexp`` of
        the row within :data:`NORMALISATION_TOLERANCE` of 0.
    truth : array_like of int, shape (T,)
        The true goal index at each step, in ``0 .. N-1``.

    Returns
    -------
    float
        The log-loss, ``>= 0``. A log-probability above 0 (possible only through rounding,
        given the normalisation check) counts as 0, so the result is never negative. It is
        ``inf`` when the true goal has probability exactly 0 (log-belief ``-inf``) at some step.

    Raises
    ------
    DataError
        If the belief is not 2-d, is empty, contains NaN or ``+inf``, or a row is not
        normalised; or if ``truth`` is not a 1-d integer array with one entry per step.
    TruthError
        If ``truth`` names a goal outside ``0 .. N-1``.

    Examples
    --------
    >>> import numpy as np
    >>> round(logloss(np.log([[0.1, 0.9], [0.5, 0.5]]), [1, 0]), 6)  # (0.045757 + 0.301030) / 2
    0.173394
    >>> round(logloss([[-1000.0 * np.log(10), 0.0]], [0]), 9)  # P(true) = 1e-1000
    1000.0
    """
    try:
        lb = np.asarray(log_belief, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise DataError(f"log_belief: expected a (T, N) array of numbers: {err}") from err
    if lb.ndim != 2 or lb.shape[0] == 0 or lb.shape[1] == 0:
        raise DataError(f"log_belief: expected a non-empty (T, N) array, got shape {lb.shape}")
    tru = _goal_indices(truth, "truth")
    if tru.shape[0] != lb.shape[0]:
        raise DataError(f"log_belief has {lb.shape[0]} steps but truth has {tru.shape[0]}")
    if np.isnan(lb).any():
        step = int(np.argwhere(np.isnan(lb))[0][0])
        raise DataError(f"log_belief: contains NaN (first at step {step})")
    if np.isposinf(lb).any():
        step = int(np.argwhere(np.isposinf(lb))[0][0])
        raise DataError(f"log_belief: contains +inf (first at step {step}); not a log-probability")
    n_goals = lb.shape[1]
    bad = (tru < 0) | (tru >= n_goals)
    if bad.any():
        step = int(np.argmax(bad))
        raise TruthError(
            f"truth names goal index {int(tru[step])} at step {step}, but the "
            f"belief has goals 0..{n_goals - 1}"
        )
    row_lse = _row_logsumexp(lb)
    off = ~(np.abs(row_lse) <= NORMALISATION_TOLERANCE)
    if off.any():
        step = int(np.argmax(off))
        raise DataError(
            f"log_belief: row {step} is not normalised (sum of probabilities "
            f"{math.exp(float(row_lse[step])):.9g}, expected 1)"
        )
    log_p_true = np.minimum(lb[np.arange(lb.shape[0]), tru], 0.0)
    return float(-np.mean(log_p_true) / _LN10) + 0.0


def round_half_up(value: float, decimals: int) -> float:
    """Round ``value`` to ``decimals`` places, halves away from zero, on its shortest repr.

    The decimal digits used are those of ``repr(float(value))``, the shortest string that
    reads back as the same float, so ``2.675`` (stored as 2.67499999...) rounds to 2.68, as a
    person reading the printed value would round it. Negative ``decimals`` round to tens,
    hundreds, ...

    Parameters
    ----------
    value : float
        The number to round. ``inf`` and ``-inf`` are returned unchanged.
    decimals : int
        Number of decimal places.

    Returns
    -------
    float
        The rounded value (``-0.0`` is returned as ``0.0``).

    Raises
    ------
    ParameterError
        If ``value`` is NaN or not a number, or ``decimals`` is not an int.

    Examples
    --------
    >>> round_half_up(0.125, 2), round_half_up(84.5, 0), round_half_up(2.675, 2)
    (0.13, 85.0, 2.68)
    >>> round_half_up(-0.5, 0)
    -1.0
    """
    if isinstance(decimals, bool) or not isinstance(decimals, (int, np.integer)):
        raise ParameterError(f"decimals: expected an int, got {decimals!r}")
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"round_half_up: expected a number, got {value!r}") from err
    if math.isnan(number):
        raise ParameterError("round_half_up: cannot round NaN")
    if math.isinf(number):
        return number
    exact = decimal.Decimal(repr(number))
    quantum = decimal.Decimal(1).scaleb(-int(decimals))
    # Enough precision for any float (up to 309 integer digits) plus the requested decimals.
    context = decimal.Context(prec=330 + max(int(decimals), 0), rounding=decimal.ROUND_HALF_UP)
    return float(exact.quantize(quantum, context=context)) + 0.0


def paper_round_accuracy(acc: float) -> float:
    """Round an accuracy to a whole percent, half up, as the paper did per trial.

    Examples
    --------
    >>> paper_round_accuracy(84.5), paper_round_accuracy(84.49)
    (85.0, 84.0)
    """
    return round_half_up(acc, 0)


def paper_round_logloss(ll: float) -> float:
    """Round a log-loss to 2 decimals, half up, as the paper did per trial.

    See Also
    --------
    paper_round_accuracy : the same for an accuracy, to a whole percent.
    round_half_up : the rounding both use, exact in decimal.

    Examples
    --------
    >>> paper_round_logloss(0.125), paper_round_logloss(13.3449)
    (0.13, 13.34)
    """
    return round_half_up(ll, 2)


@dataclass(frozen=True)
class Segment:
    """How one recogniser settled on the true goal within one segment of a trial.

    A segment runs from one intent change to the next: the change step belongs to the new
    goal and the first segment starts at step 0. The *settle step* is the first step from
    which the most probable goal (ties to the lowest index, as accuracy) is the true goal at
    every step to the segment's end.

    Attributes
    ----------
    segment : int
        1 for the trial's first segment, 2 for the next, ...
    goal : int
        The true goal's index.
    start_step, end_step : int
        First and last step of the segment (inclusive).
    duration_s : float
        ``t_end - t[start]``; ``t_end`` is the next segment's first step time or, for the
        last segment, the last step's time plus the trial's median step period.
    settle_s : float
        ``t[settle] - t[start]``, or ``duration_s`` if the segment never settled.
    settle_fraction : float
        ``settle_s / duration_s`` in [0, 1]: 0 is right from the segment's first step, 1.0
        never settled (a segment of zero duration is 0.0 if settled, else 1.0).
    settled : bool
        Whether the estimate is the true goal at the segment's last step.
    """

    segment: int
    goal: int
    start_step: int
    end_step: int
    duration_s: float
    settle_s: float
    settle_fraction: float
    settled: bool


@dataclass(frozen=True)
class SegmentRow:
    """One row of ``segments.csv``: a :class:`Segment` of one trial and method.

    ``goal`` is the true goal's name.
    """

    scenario: str
    trial: int
    method: str
    goal: str
    segment: Segment


def settle_segments(
    estimate: npt.ArrayLike, truth: npt.ArrayLike, time_s: npt.ArrayLike
) -> list[Segment]:
    """The segments of a trial and when the estimate settled on each one's goal.

    Parameters
    ----------
    estimate, truth : array_like of int, shape (T,)
        Most probable goal and true goal per step.
    time_s : array_like of float, shape (T,)
        Step times (non-decreasing).

    Examples
    --------
    Two segments over steps 0..5 at 1 s: the first settles at step 1 (1 s of 3 s), the second
    at its start:

    >>> [(s.start_step, s.end_step, s.settle_fraction, s.settled)
    ...  for s in settle_segments([1, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], range(6))]
    [(0, 2, 0.3333333333333333, True), (3, 5, 0.0, True)]
    """
    est = _goal_indices(estimate, "estimate")
    true = _goal_indices(truth, "truth")
    t = np.asarray(time_s, dtype=np.float64)
    if est.shape != true.shape or t.shape != true.shape or true.size == 0:
        raise DataError(
            f"settle_segments: estimate, truth and time_s must be 1-d of one length >= 1, "
            f"got shapes {est.shape}, {true.shape} and {t.shape}"
        )
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise DataError("settle_segments: time_s must be finite and non-decreasing")
    n = int(true.size)
    period = float(np.median(np.diff(t))) if n > 1 else 0.0
    starts = [0, *(int(i) + 1 for i in np.flatnonzero(true[1:] != true[:-1]))]
    out: list[Segment] = []
    for k, start in enumerate(starts):
        end = starts[k + 1] - 1 if k + 1 < len(starts) else n - 1
        t_end = float(t[end + 1]) if end + 1 < n else float(t[end]) + period
        duration = t_end - float(t[start])
        wrong = np.flatnonzero(est[start : end + 1] != true[start])
        settled = bool(est[end] == true[start])
        if settled:
            settle = start if wrong.size == 0 else start + int(wrong[-1]) + 1
            settle_s = float(t[settle]) - float(t[start])
            fraction = settle_s / duration if duration > 0 else 0.0
        else:
            settle_s, fraction = duration, 1.0
        out.append(
            Segment(
                segment=k + 1,
                goal=int(true[start]),
                start_step=start,
                end_step=end,
                duration_s=duration,
                settle_s=settle_s,
                settle_fraction=min(1.0, max(0.0, fraction)),
                settled=settled,
            )
        )
    return out


def earliness(segments: Sequence[Segment]) -> float:
    """A trial's earliness: the mean settle fraction of its segments (0 best, 1 worst).

    Examples
    --------
    >>> earliness(settle_segments([1, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], range(6)))
    0.16666666666666666
    """
    if not segments:
        raise DataError("earliness: expected at least one segment")
    return float(np.mean([s.settle_fraction for s in segments]))


def switches(estimate: npt.ArrayLike) -> int:
    """How many times the most probable goal changes over a trial.

    Examples
    --------
    >>> switches([0, 0, 1, 1, 0])
    2
    """
    est = _goal_indices(estimate, "estimate")
    return int(np.count_nonzero(est[1:] != est[:-1]))


@dataclass(frozen=True)
class TrialScore:
    """The metrics of one method on one trial.

    Raises
    ------
    DataError
        On construction, if a field is of the wrong type or out of range.

    Examples
    --------
    >>> TrialScore("2", 7, "ECF", 120, 54.0, 0.46).accuracy
    54.0
    """

    #: Scenario identifier (``"1"`` .. ``"4"`` for the paper's).
    scenario: str
    #: Trial number within the scenario.
    trial: int
    #: Recogniser name (``"BOIR"``, ``"RBII-1"``, ...).
    method: str
    #: Number of steps scored, ``>= 1``.
    n_steps: int
    #: Accuracy in percent, in ``[0, 100]``.
    accuracy: float
    #: Log-loss (mean ``-log10 P(true)``), ``>= 0``; not NaN, may be ``inf``.
    logloss: float
    #: Mean settle fraction of the trial's segments (:func:`earliness`), in [0, 1]; None when the
    #: step times were not given.
    earliness: float | None = None
    #: How many times the most probable goal changes (:func:`switches`).
    switches: int | None = None

    def __post_init__(self) -> None:
        where = f"score of {self.method!r} (scenario {self.scenario!r}, trial {self.trial!r})"
        for name in ("scenario", "method"):
            text = getattr(self, name)
            if not isinstance(text, str) or not text:
                raise DataError(f"{where}: {name} must be a non-empty string, got {text!r}")
        for name in ("trial", "n_steps"):
            number = getattr(self, name)
            if isinstance(number, bool) or not isinstance(number, (int, np.integer)):
                raise DataError(f"{where}: {name} must be an int, got {number!r}")
            object.__setattr__(self, name, int(number))
        if self.n_steps < 1:
            raise DataError(f"{where}: n_steps must be >= 1, got {self.n_steps}")
        for name in ("accuracy", "logloss"):
            value = getattr(self, name)
            try:
                number = float(value)
            except (TypeError, ValueError) as err:
                raise DataError(f"{where}: {name} must be a number, got {value!r}") from err
            if math.isnan(number):
                raise DataError(f"{where}: {name} is NaN")
            object.__setattr__(self, name, number)
        if not 0.0 <= self.accuracy <= 100.0:
            raise DataError(f"{where}: accuracy must be in [0, 100], got {self.accuracy}")
        if self.logloss < 0.0:
            raise DataError(f"{where}: logloss must be >= 0, got {self.logloss}")
        if self.earliness is not None:
            value = float(self.earliness)
            if not 0.0 <= value <= 1.0:
                raise DataError(f"{where}: earliness must be in [0, 1], got {self.earliness!r}")
            object.__setattr__(self, "earliness", value)
        if self.switches is not None:
            if isinstance(self.switches, bool) or not isinstance(self.switches, (int, np.integer)):
                raise DataError(f"{where}: switches must be an int, got {self.switches!r}")
            object.__setattr__(self, "switches", int(self.switches))


def score_trial(
    scenario: str,
    trial: int,
    method: str,
    log_belief: npt.ArrayLike,
    truth: npt.ArrayLike,
    time_s: npt.ArrayLike | None = None,
) -> TrialScore:
    """Score one method's natural-log beliefs over one trial.

    The estimate at each step is the most probable goal, the first index on ties (Eq. 2), as
    :attr:`boir.trial.Trace.estimate`.

    Parameters
    ----------
    scenario, trial, method
        Identify the score (see :class:`TrialScore`).
    log_belief : array_like of float, shape (T, N)
        Natural-log beliefs, rows normalised.
    truth : array_like of int, shape (T,)
        The true goal index at each step.
    time_s : array_like of float, shape (T,), optional
        Step times; with them the score has earliness and switches.

    Returns
    -------
    TrialScore
        Unrounded accuracy and log-loss.

    Raises
    ------
    DataError
        As :func:`accuracy` and :func:`logloss`.

    Examples
    --------
    >>> import numpy as np
    >>> s = score_trial("1", 3, "ECF", np.log([[0.2, 0.8], [0.7, 0.3]]), [1, 1])
    >>> s.n_steps, s.accuracy, round(s.logloss, 4)
    (2, 50.0, 0.3099)
    """
    loss = logloss(log_belief, truth)  # validates shapes and values first
    lb = np.asarray(log_belief, dtype=np.float64)
    estimate = np.argmax(lb, axis=1).astype(np.int64)
    early: float | None = None
    if time_s is not None:
        early = earliness(settle_segments(estimate, truth, time_s))
    return TrialScore(
        scenario=scenario,
        trial=trial,
        method=method,
        n_steps=int(lb.shape[0]),
        accuracy=accuracy(estimate, truth),
        logloss=loss,
        earliness=early,
        switches=None if time_s is None else switches(estimate),
    )


def score(
    trace: Trace,
    truth: npt.ArrayLike,
    scenario: str,
    trial: int,
    time_s: npt.ArrayLike | None = None,
) -> TrialScore:
    """Score a :class:`boir.trial.Trace` against the true goal per step.

    Parameters
    ----------
    trace : Trace
        One recogniser's beliefs over one trial; its ``method`` names the score.
    truth : array_like of int, shape (T,)
        The true goal per step (:attr:`boir.trial.Trial.truth_per_step`).
    scenario : str
        Scenario identifier.
    trial : int
        Trial number.
    time_s : array_like of float, optional
        Step times, for earliness and switches (:func:`settle_segments`).

    Returns
    -------
    TrialScore
        Unrounded accuracy and log-loss; round with :func:`paper_rounded` if wanted.

    Examples
    --------
    >>> import numpy as np
    >>> from boir.trial import Trace
    >>> score(Trace("BOIR", np.log([[0.25, 0.75]])), [1], "2", 4).accuracy
    100.0
    """
    return score_trial(scenario, trial, trace.method, trace.log_belief, truth, time_s)


def paper_rounded(score: TrialScore) -> TrialScore:
    """The score with accuracy rounded to a whole percent and log-loss to 2 decimals.

    Both round half up (:func:`round_half_up`), as the paper did for each trial before every
    aggregate (docs/methods.md §8). Apply it to every score before :mod:`boir.scoring.stats`.

    Examples
    --------
    >>> paper_rounded(TrialScore("1", 1, "BOIR", 200, 84.5, 0.2249)).accuracy
    85.0
    >>> paper_rounded(TrialScore("1", 1, "BOIR", 200, 84.5, 0.2250)).logloss
    0.23
    """
    return dataclasses.replace(
        score,
        accuracy=paper_round_accuracy(score.accuracy),
        logloss=paper_round_logloss(score.logloss),
    )
