"""Sweeps: every point of a grid of settings scored on the trials, in chunks (tasks) a runner
executes."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from boir.errors import DataError, ParameterError
from boir.filters.methods import get_method
from boir.fitting.batch import (
    TrialBatch,
    check_settings,
    score_settings,
)
from boir.fitting.plan import Runner, _groups_of, run_locally
from boir.fitting.space import check_fittable, fit_space
from boir.trial import FloatArray, Trial

# ---- sweeps --------------------------------------------------------------------------------------


def sweep_settings(
    method: str, grid: Mapping[str, Sequence[float]], *, n_goals: int
) -> tuple[list[dict[str, float]], dict[str, FloatArray]]:
    """Every combination of the grid: the points (as given) and the batched settings.

    Grid names are the fit space's (``angle_rate``, ``path_rate``, ``switch_probability`` ...)
    or the method's own parameter names (``weight_angle`` ...).
    """
    space = fit_space(method, n_goals=n_goals)
    params_type = get_method(method).params_type
    # The fit's names first (angle_rate ...), then the method's own: one vocabulary.
    own = {spec.name for spec in params_type.spec()}
    params_type.check_names(grid, also=[n for n in space.names if n not in own])
    for name, values in grid.items():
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
    check_settings(method, settings)  # every point in range, before any task runs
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
