"""The ROS-independent node core: plain data in and out, threads, maps, time, bad messages."""

from __future__ import annotations

import math
import re
import signal
import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from boir.errors import GoalError, ParameterError, TrajectoryError
from boir.filters.methods import get_method, registered
from boir.filters.params import BOIRAIRMParams, BOIRParams, ECFParams, RBII1Params
from boir.geometry.grid import OccupancyGrid
from boir.io.goals import GoalSet, write_goals
from boir.ros.config import (
    NodeConfig,
    UnknownParameterError,
    describe_parameter_sources,
    read_ros2_params_file,
    ros2_topic_name,
)
from boir.ros.markers import goal_markers
from boir.ros.messages import transform_pose_2d
from boir.ros.node import NodeCore
from boir.ros.records import BeliefOut, ClickIn, MapIn, PoseIn
from boir.stream import Observe
from boir.trial import Goal, StepObservation
from tests.builders import Recorder, straight_line

GOALS = (Goal("a", 8.0, 1.0), Goal("b", 8.0, 6.0), Goal("c", 1.0, 6.0))


def a_map(width: int = 10, height: int = 8, frame: str = "map") -> MapIn:
    return MapIn(
        data=[0] * (width * height), width=width, height=height, resolution_m=1.0, frame_id=frame
    )


def config(**kw: object) -> NodeConfig:
    return NodeConfig(goals=GOALS, **kw)  # type: ignore[arg-type]


def ready_core(*, log: Recorder | None = None, **kw: object) -> NodeCore:
    """A synchronous core with ``config(**kw)`` on the straight-line observer, ``a_map()`` in."""
    core = NodeCore(config(**kw), observer_factory=straight_line, log=log, synchronous=True)
    core.on_map(a_map())
    return core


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
    core = ready_core(log=log)
    out = drive(core)
    assert out is not None
    assert out.goal_names == ("a", "b", "c")
    assert out.most_probable == "a"
    assert math.isclose(sum(out.probabilities), 1.0)
    assert out.layout_label == "a|b|c"  # not commas: rostopic echo -p splits on them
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
    core = ready_core(log=log, method="BOIR")
    drive(core, t0=100.0, n=12)
    looped = core.on_pose(PoseIn(t_s=1.0, x_m=1.0, y_m=1.0, yaw_rad=0.0))
    fresh = ready_core(method="BOIR")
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
    broken = ready_core(log=log)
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
    core = ready_core(rate_hz=4.0)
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


# ---- time stamps, ROS 2 parameters, topics, frames, the field solver's process -------------------


def _drive_towards(
    core: NodeCore, goal: Goal, t0: float, n: int, start: tuple[float, float] = (1.0, 1.0)
) -> list[BeliefOut]:
    """Poses from ``start`` towards ``goal``, 4 Hz in stamp time; the beliefs returned."""
    outs = []
    for k in range(n):
        x = start[0] + (goal.x - start[0]) * k / (2 * n)
        y = start[1] + (goal.y - start[1]) * k / (2 * n)
        yaw = math.atan2(goal.y - y, goal.x - x)
        out = core.on_pose(PoseIn(t0 + 0.25 * k, x, y, yaw, frame_id="map"))
        assert out is not None
        outs.append(out)
    return outs


def test_a_click_stamped_ahead_of_the_poses_applies_at_the_next_update() -> None:
    # AMCL stamps poses with the laser scan's time, RViz stamps clicks with "now": the click's
    # stamp is 0.1 s ahead of every later pose. The click must not reset anything.
    log = Recorder()
    core = ready_core(log=log)
    drive_a = _drive_towards(core, GOALS[0], t0=10.0, n=8)
    assert drive_a[-1].most_probable == "a"
    t_last = 10.0 + 0.25 * 7
    assert core.on_click(ClickIn(t_s=t_last + 0.35, x_m=1.3, y_m=5.6, frame_id="map")) == "c"
    # The next pose is stamped 0.1 s behind the click, the ones after it too.
    after = _drive_towards(core, GOALS[2], t0=t_last + 0.25, n=12, start=(4.0, 2.0))
    assert after[0].most_probable == "c"
    assert all(b.most_probable == "c" for b in after)
    assert after[0].probabilities[2] > 0.9  # AIRM's activated belief
    assert "went back" not in log.text()
    assert "reset" not in log.text()
    core.close()


def test_stamps_slightly_out_of_order_are_taken_in_arrival_order() -> None:
    log = Recorder()
    core = ready_core(log=log, method="BOIR")
    first = core.on_pose(PoseIn(5.0, 1.0, 1.0, 0.0))
    late = core.on_pose(PoseIn(4.9, 1.5, 1.0, 0.0))  # 0.1 s older: arrival order wins
    assert first is not None
    assert late is not None
    assert late.t_s == 5.0  # taken at the last time, not reset
    assert late.probabilities != first.probabilities  # and it was used
    assert "went back" not in log.text()
    core.close()


@pytest.mark.parametrize(
    ("tolerance_s", "jump_s", "resets"), [(1.0, 0.9, 0), (1.0, 1.5, 1), (5.0, 3.0, 0)]
)
def test_a_genuine_time_reset_resets_the_belief_once(
    tolerance_s: float, jump_s: float, resets: int
) -> None:
    log = Recorder()
    core = ready_core(log=log, method="BOIR", time_jump_tolerance_s=tolerance_s)
    t_end = 100.0 + 0.25 * 11
    _drive_towards(core, GOALS[0], t0=100.0, n=12)
    # The loop starts again jump_s earlier and runs on: one reset at most, not one per pose.
    for k in range(6):
        core.on_pose(PoseIn(t_end - jump_s + 0.25 * k, 1.0, 1.0, 0.0))
    assert log.text().count("belief reset") == resets
    core.close()


def test_a_clock_jump_resets_once() -> None:
    log = Recorder()
    core = ready_core(log=log, method="BOIR")
    core.on_clock(100.0)
    _drive_towards(core, GOALS[0], t0=100.0, n=8)
    core.on_clock(102.0)
    core.on_clock(100.5)  # /clock went back: a bag loop under sim time (< the tolerance too)
    looped = core.on_pose(PoseIn(100.5, 1.0, 1.0, 0.0))
    fresh = ready_core(method="BOIR")
    first = fresh.on_pose(PoseIn(100.5, 1.0, 1.0, 0.0))
    assert looped is not None
    assert first is not None
    np.testing.assert_allclose(looped.probabilities, first.probabilities)
    assert log.text().count("belief reset") == 1
    assert "/clock went back" in log.text()
    core.close()
    fresh.close()


def test_at_a_fixed_rate_a_click_with_a_recorded_stamp_is_honoured() -> None:
    # A bag played without --clock: ticks run on wall time, the click has the bag's stamp.
    log = Recorder()
    core = ready_core(log=log, rate_hz=4.0)
    wall = 1.7e9
    for k in range(8):
        core.on_pose(PoseIn(1000.0 + 0.25 * k, 1.0 + 0.5 * k, 1.0, 0.0))
        core.tick(wall + 0.25 * k)
    assert core.on_click(ClickIn(t_s=1002.0, x_m=1.3, y_m=5.6)) == "c"
    out = core.tick(wall + 2.25)
    assert out is not None
    assert out.most_probable == "c"
    assert "reset" not in log.text()
    core.close()


def test_click_time_is_checked_for_finiteness_only() -> None:
    core = ready_core()
    drive(core, t0=50.0)
    assert core.stream.click("c", 1.0) == "c"  # long before the poses: still a click
    with pytest.raises(TrajectoryError, match="click time"):
        core.stream.click("c", math.nan)
    core.close()


def test_ros2_parameters_declared_by_rclpy_are_tolerated(tmp_path: Path) -> None:
    path = write_goals(GoalSet(GOALS), tmp_path / "goals.yaml")
    params = {
        "goals": str(path),
        "use_sim_time": False,
        # Declared by rclpy itself on every node since Iron:
        "start_type_description_service": True,
        "qos_overrides./parameter_events.publisher.depth": 1000,
    }
    c = NodeConfig.from_ros2_params(params)
    assert c.goals == GOALS
    assert c.nav_goal_topic == "goal_pose"  # RViz2's 2D Goal Pose
    assert c.clicked_point_topic == "clicked_point"
    assert NodeConfig.from_ros2_params(
        {**params, "nav_goal_topic": "none"}
    ).enabled_click_topics == ("clicked_point",)
    assert NodeConfig.from_params({"goals": str(path)}).nav_goal_topic == "move_base_simple/goal"
    with pytest.raises(
        UnknownParameterError, match=r"unknown parameters methd.*--params-file"
    ) as e:
        NodeConfig.from_ros2_params({**params, "methd": "BOIR"})
    assert e.value.names == ("methd",)
    # The ROS 1 node refuses rclpy's names: they are not parameters there.
    with pytest.raises(UnknownParameterError, match="start_type_description_service"):
        NodeConfig.from_params(params)


def test_run_time_parameter_changes_are_refused_with_a_reason(tmp_path: Path) -> None:
    c = config()
    assert c.runtime_change_rejection("use_sim_time", True) is None
    assert c.runtime_change_rejection("start_type_description_service", False) is None
    assert c.runtime_change_rejection("method", "BOIR-AIRM") is None  # unchanged: fine
    reason = c.runtime_change_rejection("method", "BOIR")
    assert reason is not None
    assert "method" in reason
    assert "restart" in reason
    assert "not a parameter" in str(c.runtime_change_rejection("colour", "red"))


def test_the_example_ros2_params_file_gives_a_valid_configuration() -> None:
    root = Path(__file__).resolve().parents[2]
    params = read_ros2_params_file(root / "launch" / "boir.ros2.yaml")
    c = NodeConfig.from_ros2_params(params)
    assert [g.name for g in c.goals] == ["a", "b", "c"]
    assert (c.method, c.rate_hz) == ("BOIR-AIRM", 4.0)


def test_ros2_params_file_errors(tmp_path: Path) -> None:
    bad = tmp_path / "p.yaml"
    bad.write_text("other_node:\n  ros__parameters: {method: BOIR}\n")
    with pytest.raises(ParameterError, match="no parameters for node 'boir'"):
        read_ros2_params_file(bad)
    bad.write_text("boir: {method: BOIR}\n")
    with pytest.raises(ParameterError, match="ros__parameters"):
        read_ros2_params_file(bad)
    bad.write_text(
        "/**:\n  ros__parameters: {method: ECF, rate_hz: 2.0}\n"
        "/boir:\n  ros__parameters: {method: BOIR}\n"
    )
    assert read_ros2_params_file(bad) == {"method": "BOIR", "rate_hz": 2.0}
    with pytest.raises(ParameterError, match="cannot read"):
        read_ros2_params_file(tmp_path / "missing.yaml")


def test_every_enumerated_parameter_is_checked_at_start_up(tmp_path: Path) -> None:
    path = str(write_goals(GoalSet(GOALS), tmp_path / "goals.yaml"))
    for name, value in (
        ("metric", "manhattan"),
        ("costmap", "gazebo"),
        ("method", "Kalman"),
        ("pose_type", "Twist"),
    ):
        # "metric 'manhattan': expected ..."; the registry's "unknown method 'Kalman'; expected"
        with pytest.raises(ParameterError, match=f"{name} '{value}'[:;] expected"):
            NodeConfig.from_params({"goals": path, name: value})
    with pytest.raises(ParameterError, match="pose topic is required"):
        NodeConfig.from_params({"goals": path, "pose_topic": "none"})
    with pytest.raises(ParameterError, match="unless map_file"):
        NodeConfig.from_params({"goals": path, "map_topic": "none"})
    assert (
        NodeConfig.from_params({"goals": path, "map_topic": "none", "map_file": "m.yaml"}).map_file
        == "m.yaml"
    )
    for name, number in (("time_jump_tolerance_s", 0), ("marker_lifetime_s", -1)):
        with pytest.raises(ParameterError, match=name):
            NodeConfig.from_params({"goals": path, name: number})
    with pytest.raises(ParameterError, match="rate_hz: expected a number"):
        NodeConfig.from_params({"goals": path, "rate_hz": True})
    c = NodeConfig.from_params(
        {"goals": path, "clicked_point_topic": "none", "nav_goal_topic": " None "}
    )
    assert c.enabled_click_topics == ()


def test_default_topics_are_relative_and_outputs_private() -> None:
    c = config()
    for name in ("pose_topic", "map_topic", "clicked_point_topic", "nav_goal_topic"):
        assert not getattr(c, name).startswith("/"), name
    for name in ("belief_topic", "belief_stamped_topic", "goal_topic", "marker_topic"):
        assert getattr(c, name).startswith("~"), name
    assert ros2_topic_name(c.belief_topic) == "~/belief"


def test_unknown_parameters_and_sources_are_described(tmp_path: Path) -> None:
    path = str(write_goals(GoalSet(GOALS), tmp_path / "goals.yaml"))
    with pytest.raises(UnknownParameterError, match=r"methd.*rosparam delete /boir/methd"):
        NodeConfig.from_params(
            {"goals": path, "methd": "BOIR"},
            unknown_hint="clear them with: rosparam delete /boir/methd",
        )
    c = NodeConfig.from_params({"goals": path, "method": "BOIR", "rate_hz": 4})
    line = describe_parameter_sources(c, command_line=["goals", "method"], server=["rate_hz"])
    assert "from the command line: goals, method" in line
    assert "from the parameter server: rate_hz" in line
    assert "click_radius_m=4.0" in line  # a default, with its value
    assert "rate_hz=" not in line  # given, so not listed as a default
    ros2 = describe_parameter_sources(
        c, command_line=["goals"], command_line_label="--ros-args", server_label=None
    )
    assert ros2.startswith("parameters from --ros-args: goals; defaults: method=")
    assert "parameter server" not in ros2


def test_poses_and_clicks_in_other_frames_use_the_transform() -> None:
    # odom's origin sits at (1, 1) in map, turned by 90°: odom (x, y) is map (1 - y, 1 + x).
    def lookup(target: str, source: str, t_s: float) -> tuple[float, float, float] | None:
        assert target == "map"
        return (1.0, 1.0, math.pi / 2) if source == "odom" else None

    log = Recorder()
    core = NodeCore(
        config(method="BOIR"),
        observer_factory=straight_line,
        log=log,
        synchronous=True,
        transform=lookup,
    )
    direct = NodeCore(config(method="BOIR"), observer_factory=straight_line, synchronous=True)
    core.on_map(a_map())
    direct.on_map(a_map())
    via_odom = core.on_pose(PoseIn(0.0, 0.0, -3.0, -math.pi / 2, frame_id="odom"))
    in_map = direct.on_pose(PoseIn(0.0, 4.0, 1.0, 0.0, frame_id="map"))
    assert via_odom is not None
    assert in_map is not None
    np.testing.assert_allclose(via_odom.probabilities, in_map.probabilities, atol=1e-9)
    # A click in odom near c = (1, 6) in map: odom (5, 0).
    assert core.on_click(ClickIn(0.1, 5.0, 0.0, frame_id="odom")) == "c"
    # A frame tf does not know: dropped with a warning, said once for a stream of them.
    for k in range(5):
        assert core.on_pose(PoseIn(0.2 + k, 1.0, 1.0, 0.0, frame_id="base_link")) is None
    assert log.text().count("frame 'base_link'") == 1
    assert "no transform" in log.text()
    # Without tf at all the warning says how to get it.
    no_tf = Recorder()
    bare = ready_core(log=no_tf)
    assert bare.on_pose(PoseIn(0.0, 1.0, 1.0, 0.0, frame_id="odom")) is None
    assert "python3-tf2-ros" in no_tf.text()
    for c in (core, direct, bare):
        c.close()


def test_transform_pose_2d_by_hand() -> None:
    # Frame at (2, 3) turned 90°: its point (1, 0) is (2, 4); a heading of 0 becomes 90°.
    x, y, yaw = transform_pose_2d(1.0, 0.0, 0.0, (2.0, 3.0, math.pi / 2))
    assert (x, y, yaw) == pytest.approx((2.0, 4.0, math.pi / 2))
    x, y, yaw = transform_pose_2d(1.0, 1.0, math.pi, (0.0, 0.0, math.pi))
    assert (x, y) == pytest.approx((-1.0, -1.0))
    assert abs(math.cos(yaw) - 1.0) < 1e-12  # π + π wraps to 0


def _big_map(cells: int) -> OccupancyGrid:
    occ = np.zeros((cells, cells), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[cells // 2, : cells // 2] = 100  # a wall, so the fields are not trivial
    return OccupancyGrid(occ, resolution_m=0.05)


def test_the_field_solver_process_is_stopped_at_once_by_close() -> None:
    log = Recorder()
    goals = (Goal("a", 5.0, 5.0), Goal("b", 60.0, 60.0), Goal("c", 5.0, 60.0))
    core = NodeCore(NodeConfig(goals=goals), log=log)
    core.set_grid(_big_map(1400))  # several seconds of solving
    helper = None
    for _ in range(6000):  # a hang guard: the solver process starts at once
        helper = core._helper
        if helper is not None:
            break
        threading.Event().wait(0.01)
    assert helper is not None, log.text()
    assert helper.returncode is None  # solving
    core.close()
    assert core._worker is not None
    core._worker.join(60)  # a hang guard only
    assert not core._worker.is_alive()
    assert helper.returncode == -signal.SIGKILL  # killed by close(), not left to finish
    assert "stopped before it finished" in log.text()
    assert not core.map_ready
    assert "cannot be used" not in log.text()  # a cancelled solve is not an error


def test_the_field_solver_process_reports_a_bad_map() -> None:
    occ = np.zeros((40, 40), dtype=np.int8)
    occ[:, 20] = 100
    grid = OccupancyGrid(occ, resolution_m=0.25)
    log = Recorder()
    inside_wall = (Goal("a", 5.1, 5.0), Goal("b", 2.0, 2.0))
    core = NodeCore(NodeConfig(goals=inside_wall), log=log, synchronous=True)
    core.set_grid(grid)
    assert not core.map_ready
    assert "cannot be used" in log.text()
    assert "GoalError" in log.text()
    core.close()


# ---- the recogniser through the registry, goal names and labels ----------------------------------


def test_the_node_builds_its_recogniser_through_the_registry() -> None:
    given = {"weight_angle": 0.5, "airm_window_s": 4.0, "rbii1_rate_per_m": 9.0}
    expected = {
        "BOIR": BOIRParams(weight_angle=0.5),
        "BOIR-AIRM": BOIRAIRMParams(weight_angle=0.5, window_s=4.0),
        "RBII-1": RBII1Params(rate_per_m=9.0),
        "ECF": ECFParams(heading_gain=7.0),
        "ECF-geometric": ECFParams(heading_gain=7.0),
    }
    for method, params in expected.items():
        c = config(method=method, ecf_heading_gain=7.0, **given)
        assert c.method_params() == params, method
        core = NodeCore(c, observer_factory=straight_line, synchronous=True)
        assert core.stream.method == method
        assert isinstance(core.stream.recognizer, type(get_method(method).recognizer(params)))
        core.close()
    rbii1 = config(method="RBII-1", rbii1_rate_per_m=9.0).method_params()
    assert isinstance(rbii1, RBII1Params)
    assert rbii1.rate_per_m == 9.0


def test_a_registered_toy_method_runs_in_the_node() -> None:
    from tests.builders import NEAREST, Nearest, NearestParams

    with registered(NEAREST):
        c = config(method="Nearest")
        assert c.method_params() == NearestParams()  # none of the node's parameters is its
        core = NodeCore(c, observer_factory=straight_line, synchronous=True)
        core.on_map(a_map())
        assert isinstance(core.stream.recognizer, Nearest)
        out = core.on_pose(PoseIn(0.0, 7.5, 1.0, 0.0, frame_id="map"))
        assert out is not None
        assert out.most_probable == "a"
        core.close()
        # A bad value is refused even where the chosen method ignores it.
        with pytest.raises(ParameterError, match=r"RBII-1\.rate_per_m: expected a number"):
            config(method="Nearest", rbii1_rate_per_m=-1.0)
    with pytest.raises(ParameterError, match="unknown method 'Nearest'; expected one of BOIR"):
        config(method="Nearest")


@pytest.mark.parametrize("bad", ["a|1", "a,1", "a\n1"])
def test_goal_names_that_would_break_the_belief_label_are_refused(bad: str) -> None:
    goals = [{"name": bad, "x": 0, "y": 0}, {"name": "b", "x": 1, "y": 0}]
    with pytest.raises(GoalError, match=r"parameter goals: goal .* contains"):
        NodeConfig(goals=goals)  # type: ignore[arg-type]
    spaced_goals = [{"name": "door a", "x": 0, "y": 0}, goals[1]]
    spaced = NodeConfig(goals=spaced_goals)  # type: ignore[arg-type]
    assert BeliefOut(0.0, ("door a", "b"), (0.5, 0.5), "door a").layout_label == "door a|b"
    assert spaced.goals[0].name == "door a"


# ---- boir's parameter file in the node, with the start-up checks ---------------------------------


def _variants_file(tmp_path: Path) -> Path:
    path = tmp_path / "variants.yaml"
    path.write_text(
        "variants:\n"
        "  - name: BOIR-sharp\n"
        "    method: BOIR\n"
        "    params: {switch_probability: 0.05}\n"
        "methods:\n"
        "  RBII-1: {rate_per_m: 2.0}\n",
        encoding="utf-8",
    )
    return path


def test_params_file_variants_run_in_the_node_through_the_registry(tmp_path: Path) -> None:
    path = str(_variants_file(tmp_path))
    log = Recorder()
    c = NodeConfig.from_params(
        {"goals": list(map(vars, GOALS)), "method": "BOIR-sharp", "params_file": path}
    )
    assert "params_file" in NodeConfig.parameter_names()
    assert c.method_params() == BOIRParams(switch_probability=0.05)
    assert c.describe_method() == f"BOIR-sharp (a variant of BOIR from params_file {path})"
    # The file names RBII-1: its value wins over the node's; a method it does not name keeps
    # the node's single parameters.
    c2 = config(params_file=path, rbii1_rate_per_m=9.0, weight_angle=0.5, method="RBII-1")
    assert c2.method_params() == RBII1Params(rate_per_m=2.0)
    assert c2.method_params("BOIR") == BOIRParams(weight_angle=0.5)
    assert "parameters from params_file" in c2.describe_method()
    core = NodeCore(c, observer_factory=straight_line, log=log, synchronous=True)
    assert core.stream.method == "BOIR"  # the base's model, with the variant's parameters
    assert core.stream.recognizer.params == BOIRParams(switch_probability=0.05)  # type: ignore[attr-defined]
    assert core.stream.on_time_jump == "raise"  # the core orders time
    core.on_map(a_map())
    out = drive(core)
    assert out is not None
    # The same poses through BOIR with the variant's parameters give the same belief.
    plain = NodeCore(
        config(method="BOIR", switch_probability=0.05),
        observer_factory=straight_line,
        synchronous=True,
    )
    plain.on_map(a_map())
    expected = drive(plain)
    assert expected is not None
    np.testing.assert_allclose(out.probabilities, expected.probabilities, rtol=0, atol=1e-12)
    core.close()
    plain.close()


def test_params_file_is_checked_at_start_up(tmp_path: Path) -> None:
    path = _variants_file(tmp_path)
    with pytest.raises(ParameterError, match=r"unknown method 'BOIR-blunt'; expected .*BOIR-sharp"):
        config(params_file=str(path), method="BOIR-blunt")
    with pytest.raises(ParameterError, match="unknown method 'BOIR-sharp'"):
        config(method="BOIR-sharp")  # a variant needs its file
    missing = tmp_path / "missing.yaml"
    with pytest.raises(ParameterError, match=f"parameter params_file: {re.escape(str(missing))}"):
        config(params_file=str(missing))
    bad = tmp_path / "bad.yaml"
    bad.write_text("variants: [{name: X, method: BOIR, params: {speed: 1}}]\n", encoding="utf-8")
    where = re.escape(str(bad))
    with pytest.raises(ParameterError, match=f"parameter params_file: {where}.*speed"):
        config(params_file=str(bad))
    # Read once, at start-up: a later change of the file does not change a running node.
    c = config(params_file=str(path), method="BOIR-sharp")
    path.write_text("{}\n", encoding="utf-8")
    assert c.method_params() == BOIRParams(switch_probability=0.05)
    # ROS 2: the parameter is boir's like the others, refused at run time with the reason.
    reason = c.runtime_change_rejection("params_file", "other.yaml")
    assert reason is not None
    assert "restart" in reason
