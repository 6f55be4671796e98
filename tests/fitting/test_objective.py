"""The fit's objective: its gradient by central differences."""

from __future__ import annotations

import numpy as np
import pytest

from boir.fitting.objective import FitProblem
from tests.builders import simulate_boir_trials


def test_gradient_matches_a_finer_difference() -> None:
    trials = simulate_boir_trials(0.03, 0.1, 0.2, n_trials=3, n_steps=30, seed=6)
    problem = FitProblem("BOIR", trials)
    z = np.log([0.02, 0.2, 0.3])
    _, grad = problem.value_and_gradient(z)
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1e-4
        fd = (problem.objective_log(z + e)[0] - problem.objective_log(z - e)[0]) / 2e-4
        assert grad[i] == pytest.approx(fd, rel=1e-4)
