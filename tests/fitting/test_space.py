"""Fit spaces: what a fit may change, within which box, and the memoryless bound on Δ."""

from __future__ import annotations

import pytest

from boir.fitting.plan import fit
from boir.fitting.space import fit_space
from tests.builders import simulate_boir_trials


def test_switch_probability_bounded_by_the_memoryless_point_and_flagged() -> None:
    # Goals that change at nearly every step: the best Δ in the box is its top, (N-1)/N.
    trials = simulate_boir_trials(0.03, 0.1, 0.95, n_trials=10, n_steps=40, n_goals=4, seed=4)
    [result] = fit(trials, ["BOIR"], starts=2)
    assert result.bounds["switch_probability"][1] == pytest.approx(0.75)
    assert result.values["switch_probability"] <= 0.75 + 1e-12
    assert "switch_probability" in result.bounds_hit
    space = fit_space("BOIR", n_goals=5)
    assert space.parameters[2].high == pytest.approx(0.8)
