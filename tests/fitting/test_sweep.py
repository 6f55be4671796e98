"""Sweeps: the grid of settings."""

from __future__ import annotations

import pytest

from boir.errors import ParameterError
from boir.fitting.sweep import sweep_settings


def test_sweep_settings_grid() -> None:
    points, settings = sweep_settings(
        "BOIR", {"angle_rate": [0.01, 0.02], "switch_probability": [0.1, 0.2, 0.3]}, n_goals=3
    )
    assert len(points) == 6
    assert points[1] == {"angle_rate": 0.01, "switch_probability": 0.2}
    assert settings["weight_angle"][0] == pytest.approx(1 / (180 * 0.01))
    with pytest.raises(ParameterError, match="BOIR: unknown parameter 'speed'"):
        sweep_settings("BOIR", {"speed": [1.0]}, n_goals=3)
