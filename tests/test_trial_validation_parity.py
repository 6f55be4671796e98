"""One rule, one message: a step's observation is validated like a trial's.

The batch path (:class:`~boir.trial.Observations`), a single :class:`~boir.trial.StepObservation`,
the plain-float check of the streaming fast path and :meth:`StreamingRecognizer.update` (both its
paths) refuse the same values with the same error class and message.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boir.errors import BoirError, DataError
from boir.filters.recognizers import BOIR
from boir.stream import StreamingRecognizer
from boir.trial import Goal, Observations, StepObservation, check_step_values

GOALS = (Goal("a", 5.0, 0.0), Goal("b", 0.0, 5.0))
GOOD = {
    "angle_deg": [10.0, 120.0],
    "path_m": [3.0, 7.0],
    "euclid_m": [3.0, 6.0],
    "term_deg": [170.0, 60.0],
}
Values = dict[str, list[float]]


def _batch(v: Values) -> None:
    Observations(**{k: np.array([x]) for k, x in v.items()})


def _step(v: Values) -> None:
    StepObservation(**{k: np.array(x) for k, x in v.items()})


def _lists(v: Values) -> None:
    check_step_values(v["angle_deg"], v["path_m"], v["euclid_m"], v["term_deg"])


def _stream_fast(v: Values) -> None:
    def values(
        x_m: float, y_m: float, yaw_rad: float
    ) -> tuple[list[float], list[float], list[float], list[float]]:
        return v["angle_deg"], v["path_m"], v["euclid_m"], v["term_deg"]

    def never(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        raise AssertionError("the fast path must be used")

    StreamingRecognizer(never, GOALS, method="BOIR", observe_values=values).update(0, 0, 0, 0)


def _stream_step(v: Values) -> None:
    def observe(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        return StepObservation(**{k: np.array(x) for k, x in v.items()})

    StreamingRecognizer(observe, GOALS, method="ECF").update(0.0, 0.0, 0.0, 0.0)


def _recognizer_step(v: Values) -> None:
    BOIR().step(StepObservation(**{k: np.array(x) for k, x in v.items()}))


PATHS: list[Callable[[Values], None]] = [
    _batch,
    _step,
    _lists,
    _stream_fast,
    _stream_step,
    _recognizer_step,
]


def _outcome(path: Callable[[Values], None], v: Values) -> tuple[type[BaseException], str] | None:
    try:
        path(v)
    except BoirError as err:
        return type(err), str(err)
    return None


BAD = [
    ("angle_deg", 400.0, "observation: angle_deg must be an unsigned bearing in 0..180 degrees"),
    ("angle_deg", -1.0, "observation: angle_deg must be an unsigned bearing in 0..180 degrees"),
    ("angle_deg", math.nan, "observation.angle_deg: contains NaN"),
    ("angle_deg", math.inf, "observation: angle_deg and euclid_m must be finite"),
    ("path_m", -0.5, "observation: path_m and euclid_m must be >= 0"),
    ("path_m", math.nan, "observation.path_m: contains NaN"),
    ("path_m", -math.inf, "observation: path_m and euclid_m must be >= 0"),
    ("euclid_m", -2.0, "observation: path_m and euclid_m must be >= 0"),
    ("euclid_m", math.nan, "observation.euclid_m: contains NaN"),
    ("euclid_m", math.inf, "observation: angle_deg and euclid_m must be finite"),
    ("term_deg", math.nan, "observation.term_deg: contains NaN"),
]


@pytest.mark.parametrize(("field", "value", "message"), BAD)
@pytest.mark.parametrize("goal", [0, 1])
def test_every_path_refuses_with_the_same_class_and_message(
    field: str, value: float, message: str, goal: int
) -> None:
    v = {k: list(x) for k, x in GOOD.items()}
    v[field][goal] = value
    outcomes = {path.__name__: _outcome(path, v) for path in PATHS}
    reference = outcomes["_batch"]
    assert reference is not None
    assert reference[0] is DataError
    assert reference[1].startswith(message)
    assert outcomes == dict.fromkeys(outcomes, reference)


@pytest.mark.parametrize(
    ("field", "value"),
    [("path_m", math.inf), ("angle_deg", 180.0), ("angle_deg", 0.0), ("euclid_m", 0.0)],
)
def test_every_path_accepts_the_edges(field: str, value: float) -> None:
    v = {k: list(x) for k, x in GOOD.items()}
    v[field][0] = value
    assert [_outcome(path, v) for path in PATHS] == [None] * len(PATHS)


_number = st.one_of(
    st.floats(-10.0, 400.0, allow_nan=False),
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, 180.0, 180.0 + 1e-12, 180.001]),
)


@settings(max_examples=150, deadline=None)
@given(st.lists(_number, min_size=8, max_size=8))
def test_batch_and_step_agree_on_any_values(numbers: list[float]) -> None:
    v = {
        "angle_deg": numbers[0:2],
        "path_m": numbers[2:4],
        "euclid_m": numbers[4:6],
        "term_deg": numbers[6:8],
    }
    reference = _outcome(_batch, v)
    for path in (_step, _lists):
        assert _outcome(path, v) == reference
