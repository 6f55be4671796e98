"""Fit tasks (one start of one method on one fold), their plan, how a runner executes them and
how their results are assembled into fits: :func:`fit`."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any, TypedDict, Unpack

import numpy as np

from boir.errors import DataError, ParameterError
from boir.filters.methods import get_method
from boir.fitting.objective import FitProblem
from boir.fitting.space import _BOUND_TOL, WEIGHTINGS, FitSpace, check_fittable, fit_space
from boir.trial import Trial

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
in order, wherever it computes them (:func:`run_locally`, or ``boir.fitting.cluster``'s Dask runner,
which ships ``trials`` to each worker once)."""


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
        Runs the tasks (``boir.fitting.cluster`` gives a Dask runner); a local loop by default. Any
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
