"""The ROS-independent node core: plain data in and out, threads, maps, time, bad messages."""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from boir.errors import GoalError, ParameterError
from boir.grid import OccupancyGrid
from boir.io.goals import GoalSet, write_goals
from boir.ros.core import (
    BeliefOut,
    ClickIn,
    MapIn,
    NodeConfig,
    NodeCore,
    PoseIn,
    goal_markers,
)
from boir.stream import Observe
from boir.trial import Goal, StepObservation

GOALS = (Goal("a", 8.0, 1.0), Goal("b", 8.0, 6.0), Goal("c", 1.0, 6.0))


class Recorder:
    """A LogSink that keeps the lines."""

    def __init__(self) -> None:
        self.lines: list[tuple[str, str]] = []
        self._lock = threading.Lock()

    def _add(self, level: str, message: str) -> None:
        with self._lock:
            self.lines.append((level, message))

    def info(self, message: str) -> None:
        self._add("info", message)

    def warning(self, message: str) -> None:
        self._add("warning", message)

    def error(self, message: str) -> None:
        self._add("error", message)

    def text(self) -> str:
        with self._lock:
            return "\n".join(f"{lvl}: {msg}" for lvl, msg in self.lines)


def straight_line(grid: OccupancyGrid, goals: Sequence[Goal]) -> Observe:
    """Euclidean path lengths: enough to drive the recogniser without fields."""
    gx = np.array([g.x for g in goals])
    gy = np.array([g.y for g in goals])

    def observe(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
        d = np.hypot(gx - x_m, gy - y_m)
        bearing = np.degrees(np.arctan2(gy - y_m, gx - x_m) - yaw_rad)
        angle = np.abs((bearing + 180.0) % 360.0 - 180.0)
        return StepObservation(angle_deg=angle, path_m=d, euclid_m=d)

    return observe


def a_map(width: int = 10, height: int = 8, frame: str = "map") -> MapIn:
    return MapIn(
        data=[0] * (width * height), width=width, height=height, resolution_m=1.0, frame_id=frame
    )


def config(**kw: object) -> NodeConfig:
    return NodeConfig(goals=GOALS, **kw)  # type: ignore[arg-type]


def drive(
    core: NodeCore, t0: float = 0.0, n: int = 10, towards: Goal = GOALS[0]
) -> BeliefOut | None:
    out = None
    for k in range(n):
        x = 1.0 + (towards.x - 1.0) * k / (2 * n)
        y = 1.0 + (towards.y - 1.0) * k / (2 * n)
        yaw = math.atan2(towards.y - y, towards.x - x)
        out = core.on_pose(PoseIn(t_s=t0 + 0.25 * k, x_m=x, y_m=y, yaw_rad=yaw, frame_id="map"))
    return out


def test_belief_follows_the_driven_goal_and_the_click() -> None:
    log = Recorder()
    core = NodeCore(config(), observer_factory=straight_line, log=log, synchronous=True)
    core.on_map(a_map())
    out = drive(core)
    assert out is not None
    assert out.goal_names == ("a", "b", "c")
    assert out.most_probable == "a"
    assert math.isclose(sum(out.probabilities), 1.0)
    assert out.layout_label == "a,b,c"
    assert core.on_click(ClickIn(t_s=2.6, x_m=1.5, y_m=5.5, frame_id="map")) == "c"
    after = core.on_pose(PoseIn(t_s=2.75, x_m=4.0, y_m=1.0, yaw_rad=0.0))
    assert after is not None
    assert after.most_probable == "c"
    assert core.on_click(ClickIn(t_s=3.0, x_m=50.0, y_m=50.0)) is None  # too far: ignored
    assert "ignored" in log.text()
    core.close()


def test_field_computation_does_not_block_and_early_poses_are_dropped() -> None:
    gate = threading.Event()
    started = threading.Event()

    def slow(grid: OccupancyGrid, goals: Sequence[Goal]) -> Observe:
        started.set()
        assert gate.wait(10.0)
        return straight_line(grid, goals)

    log = Recorder()
    core = NodeCore(config(), observer_factory=slow, log=log)
    core.on_map(a_map())  # returns at once, although the fields take "forever"
    assert started.wait(5.0)
    assert core.on_pose(PoseIn(0.0, 1.0, 1.0, 0.0)) is None
    assert core.on_pose(PoseIn(0.1, 1.0, 1.0, 0.0)) is None
    assert not core.map_ready
    assert "no map yet" in log.text()
    assert log.text().count("no map yet") == 1  # said once, not per pose
    gate.set()
    assert core.wait_for_map(5.0)
    assert core.on_pose(PoseIn(0.2, 1.0, 1.0, 0.0)) is not None
    core.close()


def test_a_new_map_replaces_the_old_one_safely() -> None:
    # Map 1 says every goal but a is far; map 2 says every goal but b is far.
    def biased(grid: OccupancyGrid, goals: Sequence[Goal]) -> Observe:
        favourite = 0 if grid.cols == 10 else 1

        def observe(x_m: float, y_m: float, yaw_rad: float) -> StepObservation:
            path = np.full(3, 20.0)
            path[favourite] = 1.0
            return StepObservation(angle_deg=np.full(3, 90.0), path_m=path, euclid_m=path)

        return observe

    log = Recorder()
    core = NodeCore(config(method="BOIR"), observer_factory=biased, log=log)
    core.on_map(a_map(width=10))
    assert core.wait_for_map(5.0)
    results: list[BeliefOut] = []
    errors: list[BaseException] = []
    stop = threading.Event()

    def poses() -> None:
        t = 0.0
        try:
            while not stop.is_set():
                out = core.on_pose(PoseIn(t, 2.0, 2.0, 0.0))
                if out is not None:
                    results.append(out)
                t += 0.01
        except BaseException as err:  # pragma: no cover - the point is that this is empty
            errors.append(err)

    threads = [threading.Thread(target=poses) for _ in range(3)]
    for th in threads:
        th.start()
    for k in range(5):  # maps arriving while poses stream in
        core.on_map(a_map(width=12 if k % 2 == 0 else 10))
    core.on_map(a_map(width=12))
    deadline = threading.Event()
    for _ in range(200):
        if results and results[-1].most_probable == "b":
            break
        deadline.wait(0.02)
    stop.set()
    for th in threads:
        th.join(5.0)
    assert not errors
    assert all(math.isclose(sum(r.probabilities), 1.0, rel_tol=1e-9) for r in results)
    assert results[-1].most_probable == "b"
    assert "replaced the previous map" in log.text()
    core.close()


def test_a_jump_back_in_time_resets_the_belief() -> None:
    log = Recorder()
    core = NodeCore(
        config(method="BOIR"), observer_factory=straight_line, log=log, synchronous=True
    )
    core.on_map(a_map())
    drive(core, t0=100.0, n=12)
    looped = core.on_pose(PoseIn(t_s=1.0, x_m=1.0, y_m=1.0, yaw_rad=0.0))
    fresh = NodeCore(config(method="BOIR"), observer_factory=straight_line, synchronous=True)
    fresh.on_map(a_map())
    first = fresh.on_pose(PoseIn(t_s=1.0, x_m=1.0, y_m=1.0, yaw_rad=0.0))
    assert looped is not None
    assert first is not None
    np.testing.assert_allclose(looped.probabilities, first.probabilities)
    assert "time went back" in log.text()
    core.close()
    fresh.close()


def test_malformed_and_wrong_frame_messages_are_dropped() -> None:
    log = Recorder()
    core = NodeCore(config(), observer_factory=straight_line, log=log, synchronous=True)
    core.on_map(a_map(frame="odom"))
    assert not core.map_ready
    core.on_map(MapIn(data=[0, 0, 0], width=5, height=5, resolution_m=1.0))  # wrong size
    assert not core.map_ready
    core.on_map(MapIn(data=[0] * 4, width=2, height=2, resolution_m=-1.0))  # bad resolution
    core.on_map(MapIn(data=[0] * 4, width=2, height=2, resolution_m=1.0, origin_yaw_rad=1.0))
    assert not core.map_ready
    core.on_map(a_map())
    assert core.map_ready
    good = core.on_pose(PoseIn(0.0, 1.0, 1.0, 0.0))
    assert good is not None
    assert core.on_pose(PoseIn(0.1, math.nan, 1.0, 0.0)) is None
    assert core.on_pose(PoseIn(math.inf, 1.0, 1.0, 0.0)) is None
    assert core.on_pose(PoseIn(0.2, 1.0, 1.0, 0.0, frame_id="odom")) is None
    assert core.on_pose(PoseIn(0.2, "x", 1.0, 0.0)) is None  # a str where a float belongs
    assert core.on_click(ClickIn(0.3, 8.0, 1.0, frame_id="base_link")) is None
    assert core.on_click(ClickIn(0.3, math.nan, 1.0)) is None
    # A map the fields cannot use (broken factory) keeps the old one.
    broken = NodeCore(config(), observer_factory=straight_line, log=log, synchronous=True)
    broken.on_map(a_map())
    broken._factory = lambda grid, goals: (_ for _ in ()).throw(GoalError("goal a in a wall"))
    broken.on_map(a_map(width=12))
    assert broken.on_pose(PoseIn(0.0, 1.0, 1.0, 0.0)) is not None
    text = log.text()
    for fragment in (
        "frame 'odom'",
        "cannot be used",
        "non-finite",
        "frame 'base_link'",
        "goal a in a wall",
        "keeping the previous map",
    ):
        assert fragment in text
    # The belief is untouched by what was dropped.
    assert core.belief.probabilities == good.probabilities
    core.close()
    broken.close()


def test_fixed_rate_updates_on_tick() -> None:
    core = NodeCore(config(rate_hz=4.0), observer_factory=straight_line, synchronous=True)
    core.on_map(a_map())
    assert core.tick(0.0) is None  # no pose yet
    assert core.on_pose(PoseIn(0.0, 1.0, 1.0, 0.0)) is None  # stored, no update
    out = core.tick(0.25)
    assert out is not None
    assert out.t_s == 0.25
    core.close()


def test_real_fields_on_a_tiny_map() -> None:
    occ = np.zeros((32, 40), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    grid = OccupancyGrid(occ, resolution_m=0.25)
    core = NodeCore(config(costmap="ros", method="BOIR"), synchronous=True)
    core.set_grid(grid)
    assert core.map_ready
    out = drive(core, n=16)
    assert out is not None
    assert out.most_probable == "a"
    core.close()


def test_markers_are_sized_and_coloured_by_probability() -> None:
    markers = goal_markers(GOALS, [0.7, 0.2, 0.1])
    spheres = [m for m in markers if m.kind == "sphere"]
    texts = [m for m in markers if m.kind == "text"]
    assert [m.goal_name for m in spheres] == ["a", "b", "c"]
    assert spheres[0].scale_m > spheres[1].scale_m > spheres[2].scale_m
    assert spheres[0].rgba[1] > spheres[2].rgba[1]  # greener
    assert len({m.marker_id for m in markers}) == 6
    assert texts[0].text == "a 70%"
    assert all(0.0 <= c <= 1.0 for m in markers for c in m.rgba)


def test_config_from_ros_parameters(tmp_path: Path) -> None:
    path = write_goals(GoalSet(GOALS), tmp_path / "goals.yaml")
    c = NodeConfig.from_params(
        {
            "goals": str(path),
            "method": "RBII-1",
            "rate_hz": 4,
            "pose_type": "Odometry",
            "pose_topic": "/odom",
        }
    )
    assert c.goals == GOALS
    assert (c.method, c.rate_hz, c.pose_type) == ("RBII-1", 4.0, "Odometry")
    listed = NodeConfig.from_params(
        {"goals": [{"name": "x", "x": 0, "y": 0}, {"name": "y", "x": 1, "y": 1}]}
    )
    assert [g.name for g in listed.goals] == ["x", "y"]
    inline = NodeConfig.from_params({"goals": "[{name: x, x: 0, y: 0}, {name: y, x: 1, y: 1}]"})
    assert inline.goals == listed.goals
    with pytest.raises(ParameterError, match="unknown parameters colour"):
        NodeConfig.from_params({"goals": str(path), "colour": "red"})
    with pytest.raises(ParameterError, match="required"):
        NodeConfig.from_params({})
    with pytest.raises(ParameterError, match="method 'Kalman'"):
        NodeConfig.from_params({"goals": str(path), "method": "Kalman"})
    with pytest.raises(ParameterError, match="pose_type"):
        NodeConfig.from_params({"goals": str(path), "pose_type": "Twist"})
    with pytest.raises(ParameterError, match="rate_hz: expected a number"):
        NodeConfig.from_params({"goals": str(path), "rate_hz": "fast"})
    with pytest.raises(GoalError, match="at least 2"):
        NodeConfig.from_params({"goals": [{"name": "x", "x": 0, "y": 0}]})
    with pytest.raises(GoalError, match=r"goals\[0\]"):
        NodeConfig.from_params({"goals": [{"name": "x"}, {"name": "y", "x": 1, "y": 1}]})


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"rate_hz": 1e9}, r"rate_hz: .*at most 1000 Hz, got 1000000000\.0"),
        ({"rate_hz": 1000.5}, r"rate_hz: .*at most 1000 Hz"),
        ({"rate_hz": -1}, r"rate_hz: expected a number >= 0"),
        ({"rate_hz": "inf"}, r"rate_hz: expected a number >= 0, got inf"),
        ({"click_radius_m": -1}, r"click_radius_m: expected a positive distance, got -1\.0"),
        ({"click_radius_m": 0}, r"click_radius_m: expected a positive distance, got 0\.0"),
        ({"click_radius_m": "nan"}, r"click_radius_m: expected a positive distance, got nan"),
        ({"airm_window_s": 0}, r"airm_window_s: expected a positive number of seconds"),
        ({"airm_window_s": "inf"}, r"airm_window_s: expected a positive number of seconds"),
    ],
)
def test_config_rejects_out_of_range_numbers(
    tmp_path: Path, params: dict[str, object], message: str
) -> None:
    # At configuration time, naming the parameter and the value; never later in a callback.
    path = write_goals(GoalSet(GOALS), tmp_path / "goals.yaml")
    with pytest.raises(ParameterError, match=message):
        NodeConfig.from_params({"goals": str(path), **params})
    assert NodeConfig.from_params({"goals": str(path), "rate_hz": 1000}).rate_hz == 1000.0
