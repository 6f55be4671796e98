"""Goals that come and go in the streaming API: by hand, on a map, properties.

The redistribution rules themselves are tested by hand in ``tests/filters/test_bayes.py``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boir.errors import GoalError, ParameterError
from boir.filters.methods import make_recognizer, method_names
from boir.filters.recognizers import (
    TimeBasedParams,
)
from boir.geometry.grid import CostmapParams, OccupancyGrid
from boir.geometry.observe import Observer
from boir.stream import StreamingRecognizer
from boir.trial import Goal

FAST = settings(max_examples=60, deadline=None)
METHOD_NAMES = method_names()


_GOALS = (Goal("a", 6.0, 0.0), Goal("b", 0.0, 6.0), Goal("c", -6.0, 0.0))


def _stream(method: str = "BOIR", goals: tuple[Goal, ...] = _GOALS) -> StreamingRecognizer:
    observer = Observer(goals)
    return StreamingRecognizer(observer.step, goals, method=method, observe_values=observer.values)


def test_streaming_add_and_remove_by_hand() -> None:
    stream = _stream(goals=_GOALS[:2])
    before = stream.update(1.0, 0.0, 0.0, 0.0).probabilities
    belief = stream.add_goal(_GOALS[2], t_s=0.5)
    assert belief.goal_names == ("a", "b", "c")
    assert belief.probabilities.tolist() == pytest.approx(
        [before[0] * 2 / 3, before[1] * 2 / 3, 1 / 3], abs=1e-12
    )
    belief = stream.update(1.5, 0.0, 0.0, 1.0)  # the observer sees all three goals now
    assert belief.goal_names == ("a", "b", "c")
    p = belief.probabilities
    after = stream.remove_goal("a", t_s=1.2)
    assert after.goal_names == ("b", "c")
    assert after.probabilities.tolist() == pytest.approx(
        [p[1] / (p[1] + p[2]), p[2] / (p[1] + p[2])], abs=1e-12
    )
    assert stream.update(1.0, 1.0, 1.5, 2.0).goal_names == ("b", "c")
    with pytest.raises(GoalError, match="at least 2"):
        stream.remove_goal("b", t_s=2.0)
    with pytest.raises(GoalError, match="no goal named"):
        stream.remove_goal("zz", t_s=2.0)
    with pytest.raises(GoalError, match="already"):
        stream.add_goal(Goal("b", 1.0, 1.0), t_s=2.0)


def test_clicks_follow_the_goal_indices() -> None:
    stream = _stream("BOIR-AIRM")
    stream.update(0.0, 0.0, 0.0, 0.0)
    stream.click("c", t_s=0.1)
    stream.remove_goal("a", t_s=0.2)
    belief = stream.update(0.0, 0.0, 0.0, 0.3)
    assert belief.most_probable == "c"  # the click still selects c, now index 1
    stream.click("b", t_s=0.4)
    assert stream.update(0.0, 0.0, 0.0, 0.6).most_probable == "b"


@pytest.mark.parametrize("method", METHOD_NAMES)
def test_every_method_changes_its_goal_set(method: str) -> None:
    stream = _stream(method)
    stream.update(1.0, 0.5, 0.2, 0.0)
    stream.add_goal(Goal("d", 0.0, -6.0), t_s=0.5)
    stream.remove_goal("b", t_s=0.6)
    belief = stream.update(1.0, 0.5, 0.2, 1.0)
    assert belief.goal_names == ("a", "c", "d")
    assert belief.probabilities.sum() == pytest.approx(1.0, abs=1e-12)


def test_time_based_filters_change_their_goal_set() -> None:
    observer = Observer(_GOALS)
    stream = StreamingRecognizer(
        observer.step,
        _GOALS,
        method="BOIR-CTG",
        observe_values=observer.values,
        timing=TimeBasedParams(),
    )
    for t in range(3):
        stream.update(0.5 * t, 0.0, 0.0, float(t))
    stream.add_goal(Goal("d", 0.0, -6.0), t_s=3.0)
    stream.remove_goal("a", t_s=3.0)
    belief = stream.update(1.5, 0.0, 0.0, 4.0)
    assert belief.goal_names == ("b", "c", "d")
    assert np.isfinite(belief.probabilities).all()


def test_on_a_map_the_new_field_is_solved_in_the_background() -> None:
    grid = OccupancyGrid(np.zeros((80, 120), dtype=np.int8), resolution_m=0.1)
    goals = (Goal("a", 10.0, 4.0), Goal("b", 1.0, 7.0))
    stream = StreamingRecognizer.from_map(
        grid,
        goals,
        costmap=CostmapParams(inscribed_radius=0, inflation_radius=0),
        method="BOIR",
    )
    try:
        stream.update(2.0, 4.0, 0.0, 0.0)
        belief = stream.add_goal(Goal("c", 2.0, 1.0), t_s=0.1, background=True)
        assert belief.goal_names == ("a", "b")
        assert belief.pending_goals == ("c",)
        stream.wait_for_goals(timeout_s=60.0)
        belief = stream.update(2.1, 4.0, 0.0, 0.2)
        assert belief.goal_names == ("a", "b", "c")
        assert belief.pending_goals == ()
        # The field is the map's: the path length to c from (2.1, 4.0) is 3.0 m straight down.
        assert stream.last_observation is not None
        assert stream.last_observation.path_m[2] == pytest.approx(3.0, abs=0.05)
        # Synchronous on a small map by default; removal drops the field.
        stream.add_goal(Goal("d", 6.0, 6.0), t_s=0.3)
        assert stream.belief.goal_names == ("a", "b", "c", "d")
        stream.remove_goal("a", t_s=0.4)
        assert stream.update(2.2, 4.0, 0.0, 0.5).goal_names == ("b", "c", "d")
        with pytest.raises(GoalError, match="off the map"):
            stream.add_goal(Goal("e", 50.0, 50.0), t_s=0.6)
    finally:
        stream.close()


def _open_room(cells: int, goals: tuple[Goal, ...]) -> StreamingRecognizer:
    """A stream on an empty square room of ``cells`` × ``cells`` at 0.1 m, no inflation."""
    grid = OccupancyGrid(np.zeros((cells, cells), dtype=np.int8), resolution_m=0.1)
    return StreamingRecognizer.from_map(
        grid, goals, costmap=CostmapParams(inscribed_radius=0, inflation_radius=0)
    )


def test_a_pending_goal_can_be_removed() -> None:
    stream = _open_room(60, (Goal("a", 5.0, 1.0), Goal("b", 1.0, 5.0)))
    try:
        stream.update(1.0, 1.0, 0.0, 0.0)
        stream.add_goal(Goal("c", 3.0, 3.0), t_s=0.1, background=True)
        belief = stream.remove_goal("c", t_s=0.2)
        assert belief.pending_goals == ()
        assert stream.update(1.0, 1.0, 0.0, 0.3).goal_names == ("a", "b")
    finally:
        stream.close()


_ACTIONS = st.lists(
    st.one_of(
        st.tuples(
            st.just("update"),
            st.floats(-8, 8),
            st.floats(-8, 8),
            st.floats(-math.pi, math.pi),
        ),
        st.tuples(st.just("add"), st.floats(-8, 8), st.floats(-8, 8), st.just(0.0)),
        st.tuples(st.just("remove"), st.integers(0, 9), st.just(0.0), st.just(0.0)),
        st.tuples(st.just("click"), st.integers(0, 9), st.just(0.0), st.just(0.0)),
    ),
    max_size=30,
)


@FAST
@given(method=st.sampled_from(METHOD_NAMES), actions=_ACTIONS, timed=st.booleans())
def test_beliefs_stay_on_the_simplex(
    method: str, actions: list[tuple[str, float, float, float]], timed: bool
) -> None:
    timing = TimeBasedParams() if timed and not method.startswith("ECF") else None
    observer = Observer(_GOALS)
    stream = StreamingRecognizer(
        observer.step, _GOALS, method=method, observe_values=observer.values, timing=timing
    )
    t = 0.0
    added = 0
    for kind, u, v, w in actions:
        t += 0.25
        if kind == "update":
            belief = stream.update(float(u), float(v), float(w), t)
        elif kind == "add":
            added += 1
            belief = stream.add_goal(Goal(f"n{added}", float(u), float(v)), t_s=t)
        elif kind == "remove" and len(stream.goal_names) > 2:
            belief = stream.remove_goal(stream.goal_names[int(u) % len(stream.goal_names)], t)
        elif kind == "click":
            stream.click(stream.goal_names[int(u) % len(stream.goal_names)], t)
            continue
        else:
            continue
        p = belief.probabilities
        assert len(p) == len(belief.goal_names) == len(stream.goal_names)
        assert np.all(np.isfinite(p))
        assert np.all(p >= 0.0)
        assert p.sum() == pytest.approx(1.0, abs=1e-9)


@FAST
@given(
    method=st.sampled_from(METHOD_NAMES),
    poses=st.lists(
        st.tuples(st.floats(-8, 8), st.floats(-8, 8), st.floats(-math.pi, math.pi)),
        min_size=1,
        max_size=8,
    ),
    x=st.floats(-8, 8),
    y=st.floats(-8, 8),
)
def test_a_goal_added_and_removed_at_once_leaves_the_belief(
    method: str, poses: list[tuple[float, float, float]], x: float, y: float
) -> None:
    stream = _stream(method)
    for k, pose in enumerate(poses):
        stream.update(*pose, float(k))
    before = stream.belief.probabilities
    t = float(len(poses))
    stream.add_goal(Goal("new", x, y), t_s=t)
    after = stream.remove_goal("new", t_s=t)
    assert after.goal_names == _GOALS_NAMES
    np.testing.assert_allclose(after.probabilities, before, rtol=1e-12, atol=1e-15)


_GOALS_NAMES = tuple(g.name for g in _GOALS)


def test_the_recogniser_keeps_at_least_two_goals() -> None:
    rec = make_recognizer("CTG")
    rec.reset(2)
    with pytest.raises(ParameterError, match="at least 2"):
        rec.remove_goal(0)  # type: ignore[attr-defined]


def test_the_map_size_decides_background_solving() -> None:
    stream = _open_room(40, (Goal("a", 3.0, 1.0), Goal("b", 1.0, 3.0)))
    try:
        stream.update(1.0, 1.0, 0.0, 0.0)
        assert stream.add_goal(Goal("c", 2.0, 2.0), t_s=0.1).goal_names == ("a", "b", "c")
        stream.background_cells = 100  # this map is "large" now
        belief = stream.add_goal(Goal("d", 3.5, 3.5), t_s=0.2)
        assert belief.pending_goals == ("d",)
        # Updates go on over the goals present while d's field is solved.
        assert stream.update(1.1, 1.0, 0.0, 0.3).goal_names[:3] == ("a", "b", "c")
        stream.wait_for_goals(timeout_s=60.0)
        assert stream.update(1.2, 1.0, 0.0, 0.4).goal_names == ("a", "b", "c", "d")
    finally:
        stream.close()
