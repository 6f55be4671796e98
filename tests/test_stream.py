"""The streaming recogniser: poses and clicks in, beliefs out; on a small map and without."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from boir.errors import GoalError, ParameterError, TrajectoryError
from boir.filters.recognizers import BOIR, boir_log_beliefs
from boir.geometry.grid import OccupancyGrid
from boir.stream import StreamingRecognizer
from boir.trial import Goal, Observations
from tests import builders

GOALS = (Goal("a", 10.0, 0.0), Goal("b", 0.0, 10.0), Goal("c", -10.0, 0.0))


# Observations on an empty plane (path = Euclidean distance).
straight_line = builders.straight_line(None, GOALS, term=True)


def drive(
    stream: StreamingRecognizer,
    towards: Goal,
    steps: int,
    t0: float = 0.0,
    start: tuple[float, float] = (0.0, 0.0),
) -> float:
    x, y = start
    yaw = math.atan2(towards.y - y, towards.x - x)
    t = t0
    for k in range(steps):
        frac = k / steps
        stream.update(x + frac * (towards.x - x) * 0.8, y + frac * (towards.y - y) * 0.8, yaw, t)
        t += 0.5
    return t


def test_converges_to_the_driven_goal() -> None:
    stream = StreamingRecognizer(straight_line, GOALS, method="BOIR")
    drive(stream, GOALS[1], 12)
    assert stream.most_probable == "b"
    assert stream.belief.probabilities.sum() == pytest.approx(1.0)
    assert stream.belief.as_dict()["b"] > 0.8


def test_stream_matches_the_batch_function() -> None:
    stream = StreamingRecognizer(straight_line, GOALS, method="BOIR")
    poses = [(0.5 * k, 0.2 * k, 0.1 * k) for k in range(15)]
    got = [stream.update(x, y, yaw, 0.6 * k).probabilities for k, (x, y, yaw) in enumerate(poses)]
    steps = [straight_line(*p) for p in poses]
    obs = Observations(
        angle_deg=np.stack([s.angle_deg for s in steps]),
        path_m=np.stack([s.path_m for s in steps]),
        euclid_m=np.stack([s.euclid_m for s in steps]),
    )
    np.testing.assert_allclose(np.log(np.array(got)), boir_log_beliefs(obs), atol=1e-12)


def test_click_on_a_name_and_on_a_point() -> None:
    stream = StreamingRecognizer(straight_line, GOALS)  # BOIR-AIRM, window 10 s
    t = drive(stream, GOALS[0], 6)
    assert stream.most_probable == "a"
    assert stream.click((0.5, 9.0), t) == "b"  # 1.1 m from b: selects b
    stream.update(2.0, 0.0, 0.0, t)
    assert stream.most_probable == "b"
    assert stream.click("c", t + 0.5) == "c"
    assert stream.update(2.0, 0.0, 0.0, t + 0.5).most_probable == "c"


def test_click_far_from_every_goal_is_logged_and_ignored(caplog: pytest.LogCaptureFixture) -> None:
    stream = StreamingRecognizer(straight_line, GOALS, click_radius_m=4.0)
    with caplog.at_level(logging.WARNING):
        assert stream.click((30.0, 30.0), 0.0) is None
    assert "more than 4.0 m from every goal" in caplog.text
    with pytest.raises(GoalError, match="no such goal"):
        stream.click("z", 0.0)


def test_airm_window_in_seconds_and_in_steps() -> None:
    seconds = StreamingRecognizer(straight_line, GOALS, airm_window_s=2.0)
    steps = StreamingRecognizer(straight_line, GOALS, airm_window_steps=4)
    for stream in (seconds, steps):
        stream.click("c", 0.0)
        for k in range(10):
            stream.update(0.0, 0.0, 0.0, 0.5 * k)
    # both windows cover 4 updates of 0.5 s: the same beliefs
    np.testing.assert_allclose(seconds.belief.probabilities, steps.belief.probabilities)
    with pytest.raises(ParameterError, match="exactly one"):
        StreamingRecognizer(straight_line, GOALS, airm_window_s=2.0, airm_window_steps=4)


def test_time_going_backwards() -> None:
    stream = StreamingRecognizer(straight_line, GOALS)
    stream.update(0.0, 0.0, 0.0, 5.0)
    with pytest.raises(TrajectoryError, match="earlier than the last update"):
        stream.update(0.0, 0.0, 0.0, 4.0)
    resetting = StreamingRecognizer(straight_line, GOALS, on_time_jump="reset")
    drive(resetting, GOALS[0], 5, t0=10.0)
    resetting.update(0.0, 0.0, math.pi / 2, 1.0)  # after a reset, one step from uniform
    fresh = StreamingRecognizer(straight_line, GOALS)
    np.testing.assert_allclose(
        resetting.belief.probabilities, fresh.update(0.0, 0.0, math.pi / 2, 1.0).probabilities
    )


@pytest.mark.parametrize("pose", [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (0.0, 0.0, math.nan)])
def test_non_finite_poses(pose: tuple[float, float, float]) -> None:
    stream = StreamingRecognizer(straight_line, GOALS)
    with pytest.raises(TrajectoryError, match="expected a finite number"):
        stream.update(*pose, 0.0)
    with pytest.raises(TrajectoryError, match="t_s"):
        stream.update(0.0, 0.0, 0.0, math.nan)


def test_bad_construction() -> None:
    with pytest.raises(GoalError, match="at least 2"):
        StreamingRecognizer(straight_line, GOALS[:1])
    with pytest.raises(GoalError, match="unique"):
        StreamingRecognizer(straight_line, (GOALS[0], GOALS[0]))
    with pytest.raises(ParameterError, match="unknown method"):
        StreamingRecognizer(straight_line, GOALS, method="nope")
    with pytest.raises(ParameterError, match="click_radius_m"):
        StreamingRecognizer(straight_line, GOALS, click_radius_m=0.0)


@pytest.mark.parametrize("method", ["BOIR", "BOIR-AIRM", "RBII-1", "ECF", "ECF-geometric"])
def test_every_recogniser_streams(method: str) -> None:
    stream = StreamingRecognizer(straight_line, GOALS, method=method)
    stream.click("a", 0.0)
    belief = stream.update(1.0, 0.0, 0.0, 0.0)
    assert belief.probabilities.sum() == pytest.approx(1.0)
    assert stream.method == method


def test_a_ready_recogniser_can_be_passed_in() -> None:
    stream = StreamingRecognizer(straight_line, GOALS, method=BOIR())
    assert stream.update(1.0, 0.0, 0.0, 0.0).most_probable == "a"


MAP = """
##########
#........#
#..####..#
#..#..#..#
#..####..#
#........#
##########
"""


def _grid(art: str, resolution_m: float) -> OccupancyGrid:
    rows = list(art.strip().splitlines())
    occ = np.array([[100 if c == "#" else 0 for c in row] for row in reversed(rows)])
    return OccupancyGrid(occ, resolution_m=resolution_m)


def test_from_map_uses_path_lengths_and_keeps_belief_when_all_unreachable(
    caplog: pytest.LogCaptureFixture,
) -> None:
    from boir.geometry.grid import CostmapParams

    grid = _grid(MAP, 1.0)
    free = CostmapParams(inscribed_radius=0.0, inflation_radius=0.0)
    goals = (Goal("left", 1.5, 1.5), Goal("right", 8.5, 1.5))
    stream = StreamingRecognizer.from_map(grid, goals, costmap=free, method="BOIR")
    belief = stream.update(1.5, 4.5, -math.pi / 2, 0.0)
    assert belief.most_probable == "left"
    obs = stream.last_observation
    assert obs is not None
    assert obs.path_m[1] >= obs.euclid_m[1]
    # Inside the walled box (x 4..6 m, y 3..4 m) nothing is reachable: the belief is kept.
    with caplog.at_level(logging.WARNING):
        kept = stream.update(4.5, 3.5, 0.0, 1.0)
    assert not kept.updated
    np.testing.assert_allclose(kept.probabilities, belief.probabilities)
    assert "unreachable" in caplog.text


@pytest.mark.parametrize("method", ["BOIR-AIRM", "RBII-1", "ECF"])
def test_fast_path_and_array_path_agree(method: str) -> None:
    from boir.geometry.fields import GoalFields
    from boir.geometry.grid import CostmapParams
    from boir.geometry.observe import Observer

    grid = _grid(MAP, 1.0)
    free = CostmapParams(inscribed_radius=0.0, inflation_radius=0.0)
    goals = (Goal("left", 1.5, 1.5), Goal("right", 8.5, 1.5), Goal("top", 5.0, 5.5))
    observer = Observer(goals, GoalFields.build(grid, goals, free))
    fast = StreamingRecognizer(observer.step, goals, method=method, observe_values=observer.values)
    slow = StreamingRecognizer(observer.step, goals, method=method)
    fast.click("top", 0.0)
    slow.click("top", 0.0)
    for k in range(12):
        pose = (1.5 + 0.5 * k, 1.5 + 0.3 * k, 0.2 * k, 0.5 * k)
        np.testing.assert_allclose(
            fast.update(*pose).probabilities, slow.update(*pose).probabilities, atol=1e-12
        )
    fast_obs, slow_obs = fast.last_observation, slow.last_observation
    assert fast_obs is not None
    assert slow_obs is not None
    np.testing.assert_allclose(fast_obs.path_m, slow_obs.path_m)


def test_non_numeric_poses_times_and_click_targets() -> None:
    stream = StreamingRecognizer(straight_line, GOALS)
    with pytest.raises(TrajectoryError, match="x_m='3'"):
        stream.update("3", 0.0, 0.0, 0.0)  # type: ignore[arg-type]
    with pytest.raises(TrajectoryError, match="t_s"):
        stream.update(0.0, 0.0, 0.0, "soon")  # type: ignore[arg-type]
    with pytest.raises(GoalError, match="expected a goal name or a map point"):
        stream.click(3, 0.0)  # type: ignore[arg-type]
    assert stream.update(np.float32(1.0), 0.0, 0.0, 0.0).most_probable == "a"  # type: ignore[arg-type]


def test_from_map_needs_two_goals_and_a_grid() -> None:
    grid = _grid(MAP, 1.0)
    with pytest.raises(GoalError, match="at least 2 goals"):
        StreamingRecognizer.from_map(grid, GOALS[:1])
    with pytest.raises(ParameterError, match="OccupancyGrid"):
        StreamingRecognizer.from_map(None, GOALS)  # type: ignore[arg-type]
