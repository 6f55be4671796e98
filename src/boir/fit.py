"""Learn a recogniser's parameters from trials, and validate them on trials the fit has not seen.

Pure: trials in, numbers out; no files, no printing (``boir fit`` and ``boir sweep`` are the
adapters). Every evaluation goes through the batched engine (:mod:`boir.batch`).

What is fitted
--------------
The objective is the log-loss of :mod:`boir.metrics`: the mean over steps of
``-log10 P(true goal)``, pooled over every step of the training trials (``weighting="step"``)
or averaged per trial first (``weighting="trial"``, each trial counts equally). It is minimised
by L-BFGS-B (scipy) in log-parameter space from several starts — the method's defaults first,
then points drawn uniformly in the log-box from a seeded generator — so a fit is deterministic.
Gradients are central differences in log space, all ``2d`` points of one gradient evaluated in
one batched call.

The fitted parameters are those the data can identify (:func:`fit_space`). BOIR's likelihood
``-(angle/angle_max)/w_angle - (path/path_max)/w_path`` (Eq. 1) depends on its weights and
maxima only through the two rates ``angle_rate = 1/(angle_max·w_angle)`` (per degree) and
``path_rate = 1/(path_max·w_path)`` (per metre): fitting weights *and* maxima would leave a
ridge of equal optima. So BOIR is fitted in ``angle_rate``, ``path_rate`` and Δ
(``switch_probability``), and reported also in the paper's terms (the weights that give those
rates with the paper's maxima, 180° and 25 m). Δ is bounded above by the memoryless point
``(N-1)/N``, where the sticky transition of Eq. 3 forgets the prior entirely.

Cross-validation folds (:func:`kfold_folds`, :func:`group_folds`) name the trials held out; the
fit runs on the rest and :func:`cross_validate` scores the default and the fitted parameters on
the held-out trials side by side.

Examples
--------
>>> space = fit_space("BOIR", n_goals=3)
>>> [p.name for p in space.parameters]
['angle_rate', 'path_rate', 'switch_probability']
>>> round(space.defaults["angle_rate"], 6), space.defaults["path_rate"]  # 1/(180·0.6), 1/(25·0.4)
(0.009259, 0.1)
>>> space.to_method_params({"angle_rate": 0.01, "path_rate": 0.2, "switch_probability": 0.1})
{'weight_angle': 0.5555555555555556, 'weight_path': 0.2, 'angle_max_deg': 180.0, \
'path_max_m': 25.0, 'switch_probability': 0.1}
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, TypedDict, Unpack

import numpy as np
import numpy.typing as npt

from boir.batch import (
    BatchScores,
    TrialBatch,
    batch_trials,
    default_settings,
    kernel_of,
    score_settings,
)
from boir.errors import DataError, ParameterError
from boir.methods import get_method
from boir.trial import FloatArray, Trial

__all__ = [
    "WEIGHTINGS",
    "CVRow",
    "FitOptions",
    "FitParameter",
    "FitProblem",
    "FitSpace",
    "FitTask",
    "Fold",
    "MethodFit",
    "StartResult",
    "SweepPart",
    "SweepRow",
    "SweepTask",
    "assemble_fits",
    "check_fittable",
    "cross_validate",
    "fit",
    "fit_space",
    "group_folds",
    "in_sample_rows",
    "kfold_folds",
    "objective_profile",
    "plan_fit",
    "plan_sweep",
    "run_locally",
    "run_sweep_task",
    "run_task",
    "score_trials",
    "start_points",
    "sweep",
    "sweep_settings",
]

#: How the objective weighs trials: every step equally, or every trial equally.
WEIGHTINGS = ("step", "trial")

_FD_STEP = 1e-5  # central-difference step in log-parameter space
_BOUND_TOL = 1e-3  # a fitted value this close (in log space) to a bound has hit it


@dataclass(frozen=True)
class FitParameter:
    """One fitted parameter: name, unit, box bounds (positive) and the method's default."""

    name: str
    unit: str
    low: float
    high: float
    default: float
    doc: str = ""


@dataclass(frozen=True)
class FitSpace:
    """The identifiable parameters of one method, and their map to the method's parameters."""

    method: str
    parameters: tuple[FitParameter, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        """Fitted parameter names, in order."""
        return tuple(p.name for p in self.parameters)

    @property
    def defaults(self) -> dict[str, float]:
        """The method's default parameters in this space."""
        return {p.name: p.default for p in self.parameters}

    @property
    def log_bounds(self) -> list[tuple[float, float]]:
        """L-BFGS-B's bounds in log space."""
        return [(math.log(p.low), math.log(p.high)) for p in self.parameters]

    def to_settings(self, values: Mapping[str, npt.ArrayLike]) -> dict[str, FloatArray]:
        """Settings for :mod:`boir.batch` (the method's parameter names) from values here.

        Values may be arrays (one per setting); names this space does not know are passed on
        as the method's own parameters (``weight_angle`` ...).
        """
        arrays = {k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in values.items()}
        out: dict[str, FloatArray] = {
            k: np.atleast_1d(np.asarray(v, dtype=np.float64)) for k, v in self.fixed.items()
        }
        for name, arr in arrays.items():
            if name == "angle_rate":
                out["weight_angle"] = 1.0 / (self.fixed["angle_max_deg"] * arr)
            elif name == "path_rate":
                out["weight_path"] = 1.0 / (self.fixed["path_max_m"] * arr)
            elif name == "threshold_fraction":
                lam = arrays.get("activated_belief", np.array([self._default_of("activated")]))
                out["threshold_belief"] = arr * lam
            else:
                out[name] = arr
        return out

    def _default_of(self, prefix: str) -> float:
        return next(p.default for p in self.parameters if p.name.startswith(prefix))

    def to_method_params(self, values: Mapping[str, float]) -> dict[str, float]:
        """The method's parameters (paper's terms) for one point of this space."""
        settings = self.to_settings(values)
        out = default_settings(self.method)
        out.update({k: float(v[0]) for k, v in settings.items()})
        return out


#: Search box of a fittable parameter without a finite range: its default × 10^±3.
_BOX_DECADES = 3.0
#: How close a probability's box comes to 0 and 1.
_PROBABILITY_MARGIN = 1e-6


def _generic_parameters(method: str, n_goals: int, skip: Iterable[str]) -> list[FitParameter]:
    """The registry's fittable parameters of ``method`` with a positive box for each."""
    defaults = default_settings(method)
    out = []
    for spec in get_method(method).params_type.spec():
        if not spec.fittable or spec.optional or spec.integer or spec.name in skip:
            continue
        default = defaults[spec.name]
        if spec.name == "switch_probability":
            # Δ above the memoryless point (N-1)/N would move belief away from the current goal.
            low, high = _PROBABILITY_MARGIN, (n_goals - 1) / n_goals
            doc = "Δ of Eq. 3, at most the memoryless point (N-1)/N"
        elif spec.high <= 1.0:
            low = max(spec.low, _PROBABILITY_MARGIN)
            high = min(spec.high, 1.0 - _PROBABILITY_MARGIN)
            doc = spec.doc
        else:
            low = max(default / 10**_BOX_DECADES, spec.low, 1e-12)
            high = min(default * 10**_BOX_DECADES, spec.high)
            doc = spec.doc
        out.append(FitParameter(spec.name, spec.unit, low, high, default, doc))
    return out


def fit_space(method: str, *, n_goals: int) -> FitSpace:
    """The identifiable parameters of ``method`` on trials of at least ``n_goals`` goals.

    The registry says which parameters are fittable and their ranges. BOIR's weights are
    replaced by the two rates its likelihood depends on (the maxima stay at their defaults);
    AIRM's tB is fitted as the fraction tB/λ, so that tB <= λ holds in the whole box; AIRM's
    window (a count of steps or seconds) is not fitted.

    Raises
    ------
    ParameterError
        For a method the registry does not know or the batched engine cannot run.
    """
    if n_goals < 2:
        raise DataError(f"trials: expected at least 2 goals, got {n_goals}")
    defaults = default_settings(method)  # ParameterError for unknown or unbatched methods
    kind, _, airm = kernel_of(method)
    if kind != "boir":
        return FitSpace(method, tuple(_generic_parameters(method, n_goals, ())))
    maxima = {"angle_max_deg": defaults["angle_max_deg"], "path_max_m": defaults["path_max_m"]}
    angle_rate = 1.0 / (maxima["angle_max_deg"] * defaults["weight_angle"])
    path_rate = 1.0 / (maxima["path_max_m"] * defaults["weight_path"])
    rates = [
        FitParameter("angle_rate", "1/deg", 1e-5, 1.0, angle_rate, "1/(angle_max·w_angle)"),
        FitParameter("path_rate", "1/m", 1e-4, 10.0, path_rate, "1/(path_max·w_path)"),
    ]
    skip = {"weight_angle", "weight_path", "threshold_belief"}
    rest = _generic_parameters(method, n_goals, skip)
    if airm:
        rest.append(
            FitParameter(
                "threshold_fraction",
                "1",
                1e-3,
                1.0,
                defaults["threshold_belief"] / defaults["activated_belief"],
                "tB / λ",
            )
        )
    return FitSpace(method, tuple(rates + rest), maxima)


def check_fittable(method: str, trials: Sequence[Trial], *, clicks_from_truth: bool) -> None:
    """Refuse a fit that cannot learn anything true.

    Raises
    ------
    ParameterError
        For a click-using method where the clicked goal is the truth label (the authors'
        recordings): the fit would learn to copy the label — λ and tB to their upper bounds,
        the window to the longest segment — so it is refused. Also when such a method meets
        no trial with clicks, or ECF no trial with ``term``.
    """
    registered = get_method(method)
    if registered.needs_clicks:
        if clicks_from_truth:
            raise ParameterError(
                f"{method}: cannot be fitted on these trials: their clicked goal is the truth "
                "label itself (the authors' recordings), so a fit would learn to copy the label "
                "(λ and tB to their upper bounds, the window to the longest segment); fit it on "
                "trials whose clicks are recorded independently (as boir simulate records them)"
            )
        if not any(t.clicks for t in trials):
            raise ParameterError(f"{method}: needs trials with clicks; these have none")
    if registered.needs_term and all(t.observations.term_deg is None for t in trials):
        raise ParameterError(
            f"{method}: needs the recorded term (term_deg); these trials have none"
        )
    kernel_of(method)  # ParameterError for a method without a batched kernel


# ---- the objective -----------------------------------------------------------------------------


@dataclass
class FitProblem:
    """One method's objective over a fixed set of trials, in log-parameter space."""

    method: str
    trials: Sequence[Trial]
    weighting: str = "step"
    space: FitSpace = field(init=False)
    batches: list[tuple[list[int], TrialBatch]] = field(init=False)
    evaluations: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if self.weighting not in WEIGHTINGS:
            raise ParameterError(
                f"weighting: expected one of {', '.join(WEIGHTINGS)}, got {self.weighting!r}"
            )
        if not self.trials:
            raise DataError(f"{self.method}: no trials to fit on")
        self.space = fit_space(self.method, n_goals=min(t.n_goals for t in self.trials))
        self.batches = batch_trials(self.trials)

    def scores(self, settings: Mapping[str, npt.ArrayLike]) -> list[tuple[list[int], BatchScores]]:
        """Batched scores of the method's settings on every trial."""
        return [
            (
                idx,
                score_settings(
                    self.method, batch, settings, with_earliness=False, with_accuracy=False
                ),
            )
            for idx, batch in self.batches
        ]

    def objective_of(self, values: Mapping[str, npt.ArrayLike]) -> FloatArray:
        """The objective at each of S points given in this space (arrays of shape (S,))."""
        parts = self.scores(self.space.to_settings(values))
        self.evaluations += int(parts[0][1].logloss.shape[0])
        if self.weighting == "step":
            total = sum(s.nll_sum.sum(axis=1) for _, s in parts)
            steps = sum(int(s.n_steps.sum()) for _, s in parts)
            out: FloatArray = np.asarray(total, dtype=np.float64) / steps
        else:
            total = sum(s.logloss.sum(axis=1) for _, s in parts)
            out = np.asarray(total, dtype=np.float64) / len(self.trials)
        return out

    def objective_log(self, z: FloatArray) -> FloatArray:
        """The objective at points of log-parameter space, z of shape (S, d)."""
        x = np.exp(np.atleast_2d(z))
        return self.objective_of({n: x[:, i] for i, n in enumerate(self.space.names)})

    def value_and_gradient(self, z: FloatArray) -> tuple[float, FloatArray]:
        """Objective and its central-difference gradient in log space, in one batched call."""
        d = z.shape[0]
        lo = np.array([b[0] for b in self.space.log_bounds])
        hi = np.array([b[1] for b in self.space.log_bounds])
        plus = np.minimum(z + _FD_STEP, hi)
        minus = np.maximum(z - _FD_STEP, lo)
        points = np.repeat(z[None, :], 2 * d + 1, axis=0)
        for i in range(d):
            points[1 + 2 * i, i] = plus[i]
            points[2 + 2 * i, i] = minus[i]
        values = self.objective_log(points)
        grad = (values[1::2] - values[2::2]) / (plus - minus)
        value = float(values[0])
        if not math.isfinite(value) or not np.isfinite(grad).all():
            # A true goal with probability 0 somewhere: steer away, never return NaN.
            return (math.inf if not math.isfinite(value) else value), np.nan_to_num(
                grad, nan=0.0, posinf=1e6, neginf=-1e6
            )
        return value, grad


# ---- starts, tasks and results -----------------------------------------------------------------


@dataclass(frozen=True)
class StartResult:
    """One L-BFGS-B run from one start."""

    start: int
    initial: dict[str, float]
    values: dict[str, float]
    objective: float
    initial_objective: float
    iterations: int
    evaluations: int
    gradient_norm: float
    converged: bool
    message: str


@dataclass(frozen=True)
class MethodFit:
    """The best of several starts for one method on one set of trials."""

    #: The method fitted.
    method: str
    #: The scenario fitted, ``"*"`` for a pooled fit.
    scenario: str
    fold: str
    n_trials: int
    n_steps: int
    weighting: str
    #: Fitted parameters in the fit space (``angle_rate`` ...).
    values: dict[str, float]
    #: The method's full parameters (paper's terms) at ``values``.
    params: dict[str, float]
    #: Training log-loss at the fit.
    objective: float
    #: Training log-loss at the method's defaults.
    default_objective: float
    #: Fitted parameters at (within 1e-3 in log of) a bound of their box.
    bounds_hit: tuple[str, ...]
    bounds: dict[str, tuple[float, float]]
    #: Every start's result.
    starts: tuple[StartResult, ...]


@dataclass(frozen=True)
class Fold:
    """A cross-validation fold: a name and the indices (into the trial list) held out."""

    name: str
    held_out: tuple[int, ...]


@dataclass(frozen=True)
class FitTask:
    """One start of one fit: the unit of work a local loop or a Dask worker runs.

    ``trial_indices`` index the full trial list, which is shipped to each worker once.
    """

    fold: str
    scenario: str
    method: str
    trial_indices: tuple[int, ...]
    start: int
    initial_log: tuple[float, ...]
    weighting: str
    max_iterations: int = 200


def start_points(space: FitSpace, n_starts: int, seed: int) -> list[tuple[float, ...]]:
    """Starts in log space: the defaults (clipped into the box), then seeded uniform draws."""
    if isinstance(n_starts, bool) or int(n_starts) != n_starts or n_starts < 1:
        raise ParameterError(f"starts: expected an integer >= 1, got {n_starts!r}")
    bounds = np.array(space.log_bounds)
    first = np.clip(np.log([p.default for p in space.parameters]), bounds[:, 0], bounds[:, 1])
    rng = np.random.default_rng(seed)
    draws = rng.uniform(bounds[:, 0], bounds[:, 1], size=(int(n_starts) - 1, len(bounds)))
    return [tuple(float(v) for v in first)] + [tuple(float(v) for v in row) for row in draws]


def run_task(trials: Sequence[Trial], task: FitTask) -> StartResult:
    """Run one start of L-BFGS-B (pure and deterministic: the same task gives the same result)."""
    from scipy.optimize import minimize

    problem = FitProblem(task.method, [trials[i] for i in task.trial_indices], task.weighting)
    names = problem.space.names
    z0 = np.asarray(task.initial_log, dtype=np.float64)
    initial_value, _ = problem.value_and_gradient(z0)
    result = minimize(
        problem.value_and_gradient,
        z0,
        jac=True,
        method="L-BFGS-B",
        bounds=problem.space.log_bounds,
        options={"maxiter": task.max_iterations, "ftol": 1e-12, "gtol": 1e-8},
    )
    z = np.asarray(result.x, dtype=np.float64)
    value, grad = problem.value_and_gradient(z)
    # The projected gradient: components pushing out of the box at a bound do not count.
    lo = np.array([b[0] for b in problem.space.log_bounds])
    hi = np.array([b[1] for b in problem.space.log_bounds])
    free = ~(((z <= lo + 1e-12) & (grad > 0)) | ((z >= hi - 1e-12) & (grad < 0)))
    return StartResult(
        start=task.start,
        initial={n: float(math.exp(v)) for n, v in zip(names, z0, strict=True)},
        values={n: float(math.exp(v)) for n, v in zip(names, z, strict=True)},
        objective=value,
        initial_objective=initial_value,
        iterations=int(result.nit),
        evaluations=problem.evaluations,
        gradient_norm=float(np.linalg.norm(np.where(free, grad, 0.0))),
        converged=bool(result.success),
        message=str(result.message),
    )


def _groups_of(
    trials: Sequence[Trial], indices: Iterable[int], by_scenario: bool
) -> dict[str, list[int]]:
    out: dict[str, list[int]] = {}
    for i in indices:
        out.setdefault(trials[i].scenario if by_scenario else "*", []).append(i)
    return out


def plan_fit(
    trials: Sequence[Trial],
    methods: Sequence[str],
    *,
    folds: Sequence[Fold] = (),
    by_scenario: bool = False,
    starts: int = 4,
    seed: int = 0,
    weighting: str = "step",
    clicks_from_truth: bool = False,
) -> list[FitTask]:
    """Every (fold × scenario × method × start) task of a fit, the in-sample fit as fold ``all``.

    Raises
    ------
    ParameterError
        As :func:`check_fittable`, for a bad weighting or start count, or an unknown method.
    """
    if weighting not in WEIGHTINGS:
        raise ParameterError(
            f"weighting: expected one of {', '.join(WEIGHTINGS)}, got {weighting!r}"
        )
    if not trials:
        raise DataError("trials: nothing to fit on")
    for method in methods:
        check_fittable(method, trials, clicks_from_truth=clicks_from_truth)
    tasks: list[FitTask] = []
    everything = Fold("all", ())
    for fold in (everything, *folds):
        held = set(fold.held_out)
        train = [i for i in range(len(trials)) if i not in held]
        if not train:
            raise ParameterError(f"fold {fold.name}: holds out every trial; nothing to fit on")
        for scenario, indices in _groups_of(trials, train, by_scenario).items():
            chosen = [trials[i] for i in indices]
            for method in methods:
                if not _applies(method, chosen):
                    continue  # e.g. a scenario without clicks for BOIR-AIRM
                space = fit_space(method, n_goals=min(t.n_goals for t in chosen))
                for k, z0 in enumerate(start_points(space, starts, seed)):
                    tasks.append(
                        FitTask(fold.name, scenario, method, tuple(indices), k, z0, weighting)
                    )
    return tasks


def _applies(method: str, trials: Sequence[Trial]) -> bool:
    """Whether ``trials`` hold the data ``method`` needs (clicks somewhere; ECF's term)."""
    registered = get_method(method)
    if registered.needs_clicks and not any(t.clicks for t in trials):
        return False
    return not (registered.needs_term and any(t.observations.term_deg is None for t in trials))


def assemble_fits(
    trials: Sequence[Trial], tasks: Sequence[FitTask], results: Sequence[StartResult]
) -> list[MethodFit]:
    """The best start per (fold, scenario, method), in the order the tasks were planned."""
    grouped: dict[tuple[str, str, str], list[tuple[FitTask, StartResult]]] = {}
    for task, result in zip(tasks, results, strict=True):
        grouped.setdefault((task.fold, task.scenario, task.method), []).append((task, result))
    out = []
    for (fold, scenario, method), pairs in grouped.items():
        task = pairs[0][0]
        chosen = [trials[i] for i in task.trial_indices]
        space = fit_space(method, n_goals=min(t.n_goals for t in chosen))
        ordered = sorted((r for _, r in pairs), key=lambda r: r.start)
        best = min(ordered, key=lambda r: (r.objective, r.start))
        bounds = dict(zip(space.names, space.log_bounds, strict=True))
        hit = tuple(
            name
            for name, value in best.values.items()
            if min(abs(math.log(value) - bounds[name][0]), abs(math.log(value) - bounds[name][1]))
            < _BOUND_TOL
        )
        default = next((r.initial_objective for r in ordered if r.start == 0), math.nan)
        out.append(
            MethodFit(
                method=method,
                scenario=scenario,
                fold=fold,
                n_trials=len(chosen),
                n_steps=sum(t.n_steps for t in chosen),
                weighting=task.weighting,
                values=best.values,
                params=space.to_method_params(best.values),
                objective=best.objective,
                default_objective=default,
                bounds_hit=hit,
                bounds={p.name: (p.low, p.high) for p in space.parameters},
                starts=tuple(ordered),
            )
        )
    return out


Runner = Callable[
    [Callable[[Sequence[Trial], Any], Any], Sequence[Trial], Sequence[Any]], list[Any]
]
"""How tasks are run: ``runner(fn, trials, tasks)`` returns ``[fn(trials, t) for t in tasks]``,
in order, wherever it computes them (:func:`run_locally`, or ``boir.dist``'s Dask runner, which
ships ``trials`` to each worker once)."""


def run_locally(
    fn: Callable[[Sequence[Trial], Any], Any], trials: Sequence[Trial], tasks: Sequence[Any]
) -> list[Any]:
    """The local runner: every task in this process, in order."""
    return [fn(trials, task) for task in tasks]


class FitOptions(TypedDict, total=False):
    """The options of :func:`fit` that plan its tasks, as :func:`plan_fit` takes them (and
    defaults them)."""

    folds: Sequence[Fold]
    by_scenario: bool
    starts: int
    seed: int
    weighting: str
    clicks_from_truth: bool


def fit(
    trials: Sequence[Trial],
    methods: Sequence[str],
    *,
    runner: Runner | None = None,
    **options: Unpack[FitOptions],
) -> list[MethodFit]:
    """Fit ``methods`` on ``trials`` (fold ``all``) and on the training part of each fold.

    Parameters
    ----------
    trials : sequence of Trial
    methods : sequence of str
    folds : sequence of Fold
        Cross-validation folds (:func:`kfold_folds`, :func:`group_folds`); none by default.
    by_scenario : bool
        One parameter set per scenario instead of one pooled set.
    starts, seed : int
        L-BFGS-B starts (the defaults first) and the seed of the others.
    weighting : {"step", "trial"}
    clicks_from_truth : bool
        The trials' clicked goals are their truth labels (the authors' recordings): refuse
        click-using methods.
    runner : callable, optional
        Runs the tasks (``boir.dist`` gives a Dask runner); a local loop by default. Any
        runner gives the same result.

    Examples
    --------
    >>> import numpy as np
    >>> from boir.trial import Observations, Trial
    >>> obs = Observations(angle_deg=np.array([[5.0, 90.0]] * 4),
    ...                    path_m=np.array([[2.0, 6.0]] * 4), euclid_m=np.ones((4, 2)))
    >>> trial = Trial("1", 1, ("a", "b"), np.arange(4.0), obs, (0,))
    >>> [f] = fit([trial], ["ECF-geometric"], starts=2)
    >>> f.objective < f.default_objective, list(f.values)
    (True, ['heading_gain'])
    """
    tasks = plan_fit(trials, methods, **options)
    results = (runner or run_locally)(run_task, trials, tasks)
    return assemble_fits(trials, tasks, results)


# ---- cross-validation --------------------------------------------------------------------------


def kfold_folds(trials: Sequence[Trial], k: int = 5, *, seed: int = 0) -> list[Fold]:
    """K folds over trials, shuffled with ``seed``; fold ``i`` holds out every k-th trial."""
    if isinstance(k, bool) or int(k) != k or not 2 <= k <= len(trials):
        raise ParameterError(f"cv: expected a fold count in 2..{len(trials)} (trials), got {k!r}")
    order = np.random.default_rng(seed).permutation(len(trials))
    return [
        Fold(str(i + 1), tuple(sorted(int(j) for j in order[i :: int(k)]))) for i in range(int(k))
    ]


def group_folds(trials: Sequence[Trial], groups: Mapping[tuple[str, int], str]) -> list[Fold]:
    """Leave-one-group-out folds: ``groups`` maps (scenario, trial) to a group (an operator).

    Raises
    ------
    DataError
        If a trial has no group, or there are fewer than two groups.
    """
    names: dict[str, list[int]] = {}
    for i, t in enumerate(trials):
        try:
            group = groups[(t.scenario, t.trial)]
        except KeyError:
            raise DataError(
                f"groups: no group for scenario {t.scenario} trial {t.trial}; every trial needs one"
            ) from None
        names.setdefault(group, []).append(i)
    if len(names) < 2:
        raise DataError(f"groups: expected at least 2 groups, got {sorted(names)}")
    return [Fold(name, tuple(idx)) for name, idx in names.items()]


@dataclass(frozen=True)
class CVRow:
    """One row of ``cv.csv``: a variant's mean scores on the held-out trials of one scenario
    (``held_out``: their trial numbers, space-separated)."""

    fold: str
    held_out: str
    scenario: str
    method: str
    variant: str
    n_trials: int
    accuracy: float
    logloss: float
    earliness: float


def score_trials(
    method: str, trials: Sequence[Trial], settings: Mapping[str, npt.ArrayLike]
) -> list[tuple[float, float, float]]:
    """(accuracy, logloss, earliness) of each trial under one setting (the method's parameter
    names; missing ones at the registry's defaults)."""
    out: list[tuple[float, float, float]] = [(0.0, 0.0, 0.0)] * len(trials)
    for idx, batch in batch_trials(trials):
        s = score_settings(method, batch, settings)
        for j, i in enumerate(idx):
            out[i] = (float(s.accuracy[0, j]), float(s.logloss[0, j]), float(s.earliness[0, j]))
    return out


def _default_and_fitted(
    fitted: MethodFit,
    part: Sequence[Trial],
    scenario: str,
    fold: str,
    held_out: str,
    *,
    names: Mapping[str, str] | None,
    defaults: Callable[[str, str], Mapping[str, float]] | None,
) -> list[CVRow]:
    """Two rows scoring ``part`` (trials of ``scenario``): the method's default parameters,
    then its fitted variant's (``fitted.params``)."""
    method = fitted.method
    base = dict(defaults(method, scenario)) if defaults else {}
    variant = (names or {}).get(method, f"{method}-fit")
    rows: list[CVRow] = []
    for label, setting in ((method, base), (variant, fitted.params)):
        s = score_trials(method, part, setting)
        rows.append(
            CVRow(
                fold=fold,
                held_out=held_out,
                scenario=scenario,
                method=method,
                variant=label,
                n_trials=len(part),
                accuracy=float(np.mean([v[0] for v in s])),
                logloss=float(np.mean([v[1] for v in s])),
                earliness=float(np.mean([v[2] for v in s])),
            )
        )
    return rows


def cross_validate(
    trials: Sequence[Trial],
    fits: Sequence[MethodFit],
    folds: Sequence[Fold],
    *,
    names: Mapping[str, str] | None = None,
    defaults: Callable[[str, str], Mapping[str, float]] | None = None,
) -> list[CVRow]:
    """Score the default and the fitted parameters on each fold's held-out trials.

    ``defaults(method, scenario)`` gives a method's default parameters (its parameter names)
    per scenario; the batched defaults otherwise. ``names`` maps a method to its fitted
    variant's name (``f"{method}-fit"`` by default).
    """
    by_key = {(f.fold, f.scenario, f.method): f for f in fits}
    methods = list(dict.fromkeys(f.method for f in fits))
    rows: list[CVRow] = []
    for fold in folds:
        held = [trials[i] for i in fold.held_out]
        scenarios = list(dict.fromkeys(t.scenario for t in held))
        for scenario in scenarios:
            part = [t for t in held if t.scenario == scenario]
            label = " ".join(str(t.trial) for t in part)
            for method in methods:
                fitted = by_key.get((fold.name, scenario, method)) or by_key.get(
                    (fold.name, "*", method)
                )
                if fitted is None:
                    continue
                rows += _default_and_fitted(
                    fitted, part, scenario, fold.name, label, names=names, defaults=defaults
                )
    return rows


def in_sample_rows(
    trials: Sequence[Trial],
    fits: Sequence[MethodFit],
    *,
    names: Mapping[str, str] | None = None,
    defaults: Callable[[str, str], Mapping[str, float]] | None = None,
) -> list[CVRow]:
    """The in-sample fits (fold ``all``) scored on their own trials, per scenario, default and
    fitted side by side — the figures an evaluation with the fitted variant reproduces."""
    rows: list[CVRow] = []
    for f in fits:
        if f.fold != "all":
            continue
        chosen = [t for t in trials if f.scenario in ("*", t.scenario)]
        for scenario in dict.fromkeys(t.scenario for t in chosen):
            part = [t for t in chosen if t.scenario == scenario]
            rows += _default_and_fitted(
                f, part, scenario, "all", "", names=names, defaults=defaults
            )
    return rows


def objective_profile(
    trials: Sequence[Trial],
    fitted: MethodFit,
    parameter: str = "switch_probability",
    n_points: int = 41,
) -> tuple[FloatArray, FloatArray]:
    """The training objective along one fitted parameter over its box (evenly spaced for a
    probability, log-spaced otherwise), the others at their fitted values:
    ``(values, objective)``."""
    problem = FitProblem(fitted.method, trials, fitted.weighting)
    if parameter not in problem.space.names:
        raise ParameterError(
            f"{fitted.method}: no fitted parameter {parameter!r}; "
            f"expected one of {', '.join(problem.space.names)}"
        )
    low, high = fitted.bounds[parameter]
    # A probability is shown on a linear axis, a rate on a logarithmic one.
    grid = np.linspace(low, high, n_points) if high <= 1.0 else np.geomspace(low, high, n_points)
    values: dict[str, Any] = {k: np.full(n_points, v) for k, v in fitted.values.items()}
    values[parameter] = grid
    return grid, problem.objective_of(values)


# ---- sweeps --------------------------------------------------------------------------------------


def sweep_settings(
    method: str, grid: Mapping[str, Sequence[float]], *, n_goals: int
) -> tuple[list[dict[str, float]], dict[str, FloatArray]]:
    """Every combination of the grid: the points (as given) and the batched settings.

    Grid names are the fit space's (``angle_rate``, ``path_rate``, ``switch_probability`` ...)
    or the method's own parameter names (``weight_angle`` ...).
    """
    space = fit_space(method, n_goals=n_goals)
    known = set(space.names) | {spec.name for spec in get_method(method).params_type.spec()}
    for name, values in grid.items():
        if name not in known:
            raise ParameterError(
                f"grid: {method} has no parameter {name!r}; expected one of "
                f"{', '.join(sorted(known))}"
            )
        if len(values) == 0:
            raise ParameterError(f"grid: {name} has no values")
    names = list(grid)
    points = [
        dict(zip(names, combo, strict=True))
        for combo in itertools.product(*(list(map(float, grid[n])) for n in names))
    ]
    columns = {n: np.array([p[n] for p in points]) for n in names}
    fitted_names = [n for n in names if n in space.names]
    settings = space.to_settings({n: columns[n] for n in fitted_names})
    for n in names:
        if n not in space.names:
            settings[n] = columns[n]
    n_points = len(points)
    settings = {k: np.broadcast_to(v, (n_points,)).copy() for k, v in settings.items()}
    return points, settings


@dataclass(frozen=True)
class SweepTask:
    """One chunk of settings over one batch of trials (of one goal count)."""

    method: str
    trial_indices: tuple[int, ...]
    first_setting: int
    settings: Mapping[str, tuple[float, ...]]


@dataclass(frozen=True)
class SweepPart:
    """The per-trial scores of one :class:`SweepTask`, shapes (settings, trials)."""

    task: SweepTask
    accuracy: FloatArray
    logloss: FloatArray
    earliness: FloatArray


@dataclass(frozen=True)
class SweepRow:
    """One row of ``sweep.csv``: the mean scores of one setting on one scenario's trials."""

    setting: int
    point: dict[str, float]
    scenario: str
    method: str
    n_trials: int
    accuracy: float
    logloss: float
    earliness: float


def plan_sweep(
    trials: Sequence[Trial],
    method: str,
    settings: Mapping[str, FloatArray],
    *,
    chunk_size: int = 100,
    trials_per_task: int = 0,
) -> list[SweepTask]:
    """Tasks of setting-chunks × trial batches (0 trials per task: one batch per goal count)."""
    n_points = max(len(v) for v in settings.values())
    by_goals: dict[int, list[int]] = {}
    for i, t in enumerate(trials):
        by_goals.setdefault(t.n_goals, []).append(i)
    tasks = []
    for indices in by_goals.values():
        size = trials_per_task or len(indices)
        for start in range(0, len(indices), size):
            part = tuple(indices[start : start + size])
            for lo in range(0, n_points, chunk_size):
                chunk = {
                    k: tuple(
                        float(x) for x in np.broadcast_to(v, (n_points,))[lo : lo + chunk_size]
                    )
                    for k, v in settings.items()
                }
                tasks.append(SweepTask(method, part, lo, chunk))
    return tasks


def run_sweep_task(trials: Sequence[Trial], task: SweepTask) -> SweepPart:
    """Score one task's settings on its trials."""
    batch = TrialBatch.from_trials([trials[i] for i in task.trial_indices])
    s = score_settings(task.method, batch, {k: np.asarray(v) for k, v in task.settings.items()})
    return SweepPart(task, s.accuracy, s.logloss, s.earliness)


def sweep(
    trials: Sequence[Trial],
    method: str,
    grid: Mapping[str, Sequence[float]],
    *,
    by_scenario: bool = True,
    chunk_size: int = 100,
    trials_per_task: int = 0,
    runner: Runner | None = None,
) -> list[SweepRow]:
    """Every combination of ``grid`` scored on ``trials``: rows per setting and scenario (and,
    unless ``by_scenario``, also over all trials, scenario ``"all"``), in setting order.

    Examples
    --------
    A four-step trial that heads for goal a all along:

    >>> import numpy as np
    >>> from boir.trial import Observations, Trial
    >>> steps = np.ones((4, 2))
    >>> obs = Observations(angle_deg=steps * [5.0, 90.0], path_m=steps * [2.0, 6.0],
    ...                    euclid_m=steps)
    >>> trial = Trial(scenario="1", trial=1, goal_names=("a", "b"), time_s=np.arange(4.0),
    ...               observations=obs, truth_sequence=(0,))
    >>> rows = sweep([trial], "BOIR", {"switch_probability": [0.1, 0.5]})
    >>> [(r.point["switch_probability"], r.scenario, round(r.accuracy)) for r in rows]
    [(0.1, '1', 100), (0.5, '1', 100)]
    """
    if not trials:
        raise DataError("trials: nothing to sweep over")
    check_fittable(method, trials, clicks_from_truth=False)
    points, settings = sweep_settings(method, grid, n_goals=min(t.n_goals for t in trials))
    tasks = plan_sweep(
        trials, method, settings, chunk_size=chunk_size, trials_per_task=trials_per_task
    )
    parts: list[SweepPart] = (runner or run_locally)(run_sweep_task, trials, tasks)
    n = len(points)
    acc, ll, early = (np.zeros((n, len(trials))) for _ in range(3))
    for part in parts:
        lo, hi = part.task.first_setting, part.task.first_setting + part.accuracy.shape[0]
        cols = list(part.task.trial_indices)
        acc[lo:hi, cols], ll[lo:hi, cols], early[lo:hi, cols] = (
            part.accuracy,
            part.logloss,
            part.earliness,
        )
    groups = _groups_of(trials, range(len(trials)), True)
    if not by_scenario:
        groups["all"] = list(range(len(trials)))
    rows = []
    for k, point in enumerate(points):
        for scenario, cols in groups.items():
            rows.append(
                SweepRow(
                    setting=k,
                    point=point,
                    scenario=scenario,
                    method=method,
                    n_trials=len(cols),
                    accuracy=float(acc[k, cols].mean()),
                    logloss=float(ll[k, cols].mean()),
                    earliness=float(early[k, cols].mean()),
                )
            )
    return rows
