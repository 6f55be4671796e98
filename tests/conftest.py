"""Shared fixtures: small recordings in the authors' layout, made on the fly."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

SHARED = Path(__file__).resolve().parents[2] / "shared"

# No wall-clock limits in tests (CONTRIBUTING): hypothesis's per-example deadline and its
# "input generation is slow" check both fail on a loaded 2-core CI machine for reasons that
# are not the code's (a one-second stall in one draw failed test_stats once). Tests that set
# their own settings keep them; these are the defaults underneath.
settings.register_profile("boir", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("boir")


def write_value_file(path: Path, times_ns: Iterable[int], values: Iterable[float]) -> None:
    """One recording file: an empty first line, then ``ROS_time_ns,value`` rows."""
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = "".join(f"{t},{v}\n" for t, v in zip(times_ns, values, strict=True))
    path.write_text("\n" + rows, encoding="utf-8")


def make_trial_files(
    scenario_dir: Path,
    trial: int,
    obs: dict[str, np.ndarray],
    *,
    change_steps: Sequence[int] = (),
    click_steps: Sequence[int] = (),
    t0_ns: int = 10_000_000_000_000,
    period_ns: int = 600_000_000,
) -> list[int]:
    """Write one trial (arrays steps × goals) in the authors' layout; returns path1's times."""
    angle_deg, path_m, euclid_m = obs["angle_deg"], obs["path_m"], obs["euclid_m"]
    term_deg = obs["term_deg"]
    n_steps, n_goals = angle_deg.shape
    times = [t0_ns + period_ns * i for i in range(n_steps)]
    tag = f"{trial:02d}"
    for k in range(n_goals):
        # Other files' times differ slightly from path1's, as in the recordings.
        jitter = [t + 1_000 * (k + 1) for t in times]
        write_value_file(
            scenario_dir / "angle" / f"angle{k + 1}_{tag}.text", jitter, angle_deg[:, k]
        )
        write_value_file(
            scenario_dir / "path" / f"path{k + 1}_{tag}.text",
            times if k == 0 else jitter,
            path_m[:, k],
        )
        write_value_file(
            scenario_dir / "euclidean" / f"dis{k + 1}_{tag}.text", jitter, euclid_m[:, k]
        )
        write_value_file(scenario_dir / "term" / f"term{k + 1}_{tag}.text", jitter, term_deg[:, k])
    if change_steps:
        write_value_file(
            scenario_dir / "change" / f"change_{tag}.text",
            [times[s] for s in change_steps],
            [1] * len(change_steps),
        )
    if click_steps:
        write_value_file(
            scenario_dir / "click" / f"click_{tag}.text",
            [times[s] for s in click_steps],
            [1] * len(click_steps),
        )
    return times


def toy_observations(n_steps: int, n_goals: int, seed: int) -> dict[str, np.ndarray]:
    """Plausible random observations: angles 0..180, paths >= distances."""
    rng = np.random.default_rng(seed)
    euclid = rng.uniform(0.5, 20.0, (n_steps, n_goals))
    return {
        "angle_deg": rng.uniform(0.0, 180.0, (n_steps, n_goals)),
        "path_m": euclid * rng.uniform(1.0, 1.5, (n_steps, n_goals)),
        "euclid_m": euclid,
        "term_deg": rng.uniform(0.0, 180.0, (n_steps, n_goals)),
    }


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
