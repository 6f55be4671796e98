"""Shared fixtures (plain builders are in ``tests/builders.py``): small recordings in the
authors' layout made on the fly, the field cache in a test folder, hypothesis's profile."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from tests.builders import make_trial_files, toy_observations

# No wall-clock limits in tests (CONTRIBUTING): hypothesis's per-example deadline and its
# "input generation is slow" check both fail on a loaded 2-core CI machine for reasons that
# are not the code's (a one-second stall in one draw failed test_stats once). Tests that set
# their own settings keep them; these are the defaults underneath.
settings.register_profile("boir", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("boir")


@pytest.fixture
def recordings(tmp_path: Path) -> Callable[..., Path]:
    """Factory: a data_collection folder with scenario 1 (3 goals, a change) and scenario 3
    (3 goals, a change and clicks), two trials each; returns the folder."""

    def build(n_trials: int = 2, n_steps: int = 12) -> Path:
        root = tmp_path / "data_collection"
        for scenario, changes, clicks in (("1", [5], []), ("3", [4, 8], [0, 4, 8])):
            for trial in range(1, n_trials + 1):
                obs = toy_observations(n_steps, 3, seed=int(scenario) * 100 + trial)
                make_trial_files(
                    root / f"data{scenario}", trial, obs, change_steps=changes, click_steps=clicks
                )
        return root

    return build


@pytest.fixture(autouse=True)
def _field_cache_in_tmp(
    tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Commands that cache fields by default (``boir demo``) cache into a test folder."""
    monkeypatch.setenv("BOIR_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "field-cache"))
