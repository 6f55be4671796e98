"""The fit's objective: one method's log-loss over a fixed set of trials, in log-parameter space
(central-difference gradients, every point of one gradient in one batched call)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from boir.errors import DataError, ParameterError
from boir.fitting.batch import (
    BatchScores,
    TrialBatch,
    batch_trials,
    score_settings,
)
from boir.fitting.space import _FD_STEP, WEIGHTINGS, FitSpace, fit_space
from boir.trial import FloatArray, Trial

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
