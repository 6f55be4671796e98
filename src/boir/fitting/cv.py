"""Cross-validation: folds (k-fold, by group), default against fitted parameters on held-out
trials, in-sample rows and the objective's profile along one parameter."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError
from boir.fitting.batch import (
    batch_trials,
    score_settings,
)
from boir.fitting.objective import FitProblem
from boir.fitting.plan import Fold, MethodFit
from boir.trial import FloatArray, Trial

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
