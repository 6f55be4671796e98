"""Plain data types validate themselves when built."""

from __future__ import annotations

import math

import numpy as np
import pytest

from boir.errors import DataError, TruthError
from boir.trial import Click, Goal, Observations, Trace, Trial


def _obs(**override: np.ndarray) -> Observations:
    fields = {
        "angle_deg": np.full((4, 2), 10.0),
        "path_m": np.full((4, 2), 3.0),
        "euclid_m": np.full((4, 2), 2.0),
    }
    fields.update(override)
    return Observations(**fields)


def _trial(**override: object) -> Trial:
    fields: dict[str, object] = {
        "scenario": "1",
        "trial": 1,
        "goal_names": ("a", "b"),
        "time_s": np.arange(4, dtype=np.float64),
        "observations": _obs(),
        "truth_sequence": (0, 1),
        "change_steps": (2,),
    }
    fields.update(override)
    return Trial(**fields)  # type: ignore[arg-type]


def test_truth_per_step_and_clicks() -> None:
    trial = _trial(clicks=(Click(0, 0), Click(2, 1), Click(2, 0)))
    assert trial.truth_per_step.tolist() == [0, 0, 1, 1]
    assert trial.click_goal_per_step == [0, None, 0, None]  # the latest click of a step wins
    assert trial.observations.at(1).angle_deg.tolist() == [10.0, 10.0]


def test_arrays_are_read_only_copies() -> None:
    source = np.full((4, 2), 10.0)
    obs = _obs(angle_deg=source)
    source[0, 0] = 99.0
    assert obs.angle_deg[0, 0] == 10.0
    with pytest.raises(ValueError, match="read-only"):
        obs.angle_deg[0, 0] = 1.0


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"angle_deg": np.full((4, 2), np.nan)}, "NaN"),
        ({"angle_deg": np.full((4, 2), 190.0)}, r"0\.\.180"),
        ({"angle_deg": np.full((4, 2), -1.0)}, r"0\.\.180"),
        ({"path_m": np.full((4, 2), -1.0)}, ">= 0"),
        ({"euclid_m": np.full((4, 2), np.inf)}, "finite"),
        ({"path_m": np.full((3, 2), 1.0)}, "shape"),
        (
            {
                "angle_deg": np.full((4, 1), 1.0),
                "path_m": np.ones((4, 1)),
                "euclid_m": np.ones((4, 1)),
            },
            "at least 2 goals",
        ),
    ],
)
def test_bad_observations(override: dict[str, np.ndarray], message: str) -> None:
    with pytest.raises(DataError, match=message):
        _obs(**override)


def test_unreachable_goal_is_an_infinite_path() -> None:
    assert math.isinf(_obs(path_m=np.full((4, 2), np.inf)).path_m[0, 0])


@pytest.mark.parametrize(
    ("override", "error", "message"),
    [
        ({"truth_sequence": (0, 5)}, TruthError, "goal index 5"),
        ({"truth_sequence": (0,)}, TruthError, "1 truth goals for 1 changes"),
        ({"truth_sequence": (0, 1, 0)}, TruthError, "3 truth goals for 1 changes"),
        ({"truth_sequence": ()}, TruthError, "empty"),
        ({"change_steps": (9,)}, DataError, "change steps"),
        ({"time_s": np.array([0.0, 2.0, 1.0, 3.0])}, DataError, "non-decreasing"),
        ({"goal_names": ("a", "a")}, DataError, "not unique"),
        ({"goal_names": ("a",)}, DataError, "1 goal names for 2 goals"),
        ({"clicks": (Click(1, 7),)}, DataError, "outside"),
        ({"poses": np.zeros((4, 2))}, DataError, r"expected \(4, 3\)"),
        ({"scenario": ""}, DataError, "scenario name ''"),
        ({"scenario": "a/b"}, DataError, "without '/'"),
    ],
)
def test_bad_trials(override: dict[str, object], error: type[Exception], message: str) -> None:
    with pytest.raises(error, match=message):
        _trial(**override)


def test_goal_and_trace() -> None:
    with pytest.raises(DataError, match="finite"):
        Goal("a", math.nan, 0.0)
    with pytest.raises(DataError, match="non-empty"):
        Goal("", 0.0, 0.0)
    trace = Trace("BOIR", np.log([[0.2, 0.8], [0.5, 0.5]]))
    assert trace.estimate.tolist() == [1, 0]  # the first index on ties (Eq. 2)
    np.testing.assert_allclose(trace.belief.sum(axis=1), 1.0)
