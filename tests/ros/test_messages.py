"""Tests of boir.ros.messages: the message table and duck-typed message parsing."""

from __future__ import annotations

import math
import subprocess
import sys
from types import SimpleNamespace

import pytest

from boir.errors import GoalError, MapError
from boir.ros.messages import (
    CLICK_TYPES,
    MAP_TYPE,
    POSE_TYPE_NAMES,
    POSE_TYPES,
    belief_label,
    check_goal_names,
    delete_all_markers,
    fill_marker,
    goal_names_from_label,
    grid_from_msg,
    message_class,
    norm_frame,
    point_of,
    pose_of,
    yaw_from_quaternion,
)


def test_from_message_like_object() -> None:
    yaw = 0.0
    msg = SimpleNamespace(
        info=SimpleNamespace(
            width=2,
            height=1,
            resolution=0.5,
            origin=SimpleNamespace(
                position=SimpleNamespace(x=1.0, y=2.0),
                orientation=SimpleNamespace(x=0.0, y=0.0, z=math.sin(yaw / 2), w=1.0),
            ),
        ),
        data=[0, 100],
    )
    grid = grid_from_msg(msg)
    assert grid.occupancy.tolist() == [[0, 100]]
    assert (grid.origin_x_m, grid.origin_y_m, grid.resolution_m) == (1.0, 2.0, 0.5)
    rotated = SimpleNamespace(**vars(msg))
    rotated.info = SimpleNamespace(**vars(msg.info))
    rotated.info.origin = SimpleNamespace(
        position=msg.info.origin.position,
        orientation=SimpleNamespace(x=0.0, y=0.0, z=math.sin(0.3), w=math.cos(0.3)),
    )
    with pytest.raises(MapError, match="yaw"):
        grid_from_msg(rotated)
    with pytest.raises(MapError, match="not an OccupancyGrid"):
        grid_from_msg(object())


def _pose(x: float, y: float, yaw: float) -> SimpleNamespace:
    return SimpleNamespace(
        position=SimpleNamespace(x=x, y=y, z=0.0),
        orientation=SimpleNamespace(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
    )


def test_yaw_from_quaternion_hand_values() -> None:
    # yaw θ about z is the quaternion (0, 0, sin θ/2, cos θ/2)
    for yaw in (0.0, 0.5, -1.0, math.pi / 2, 3.0):
        q = SimpleNamespace(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
        assert yaw_from_quaternion(q) == pytest.approx(yaw, abs=1e-12)


def test_one_pose_table_for_bags_and_nodes() -> None:
    from boir.io import bags
    from boir.ros import records

    assert (
        records.POSE_TYPES
        == tuple(POSE_TYPE_NAMES)
        == (
            "PoseWithCovarianceStamped",
            "PoseStamped",
            "Odometry",
        )
    )
    assert bags.POSE_TYPES == POSE_TYPES == tuple(POSE_TYPE_NAMES.values())
    assert bags.CLICK_TYPES == CLICK_TYPES


@pytest.mark.parametrize("short", [True, False])
def test_pose_of_every_pose_type(short: bool) -> None:
    header = SimpleNamespace(frame_id="/map")
    stamped = SimpleNamespace(header=header, pose=_pose(1.0, 2.0, 0.5))
    covariance = SimpleNamespace(header=header, pose=SimpleNamespace(pose=_pose(1.0, 2.0, 0.5)))
    for name, full in POSE_TYPE_NAMES.items():
        msg = stamped if name == "PoseStamped" else covariance
        frame, x, y, yaw = pose_of(msg, name if short else full)
        assert (frame, x, y) == ("/map", 1.0, 2.0)
        assert yaw == pytest.approx(0.5)
    assert norm_frame("/map") == norm_frame("map") == "map"


def test_point_of_both_click_types() -> None:
    header = SimpleNamespace(frame_id="map")
    point = SimpleNamespace(header=header, point=SimpleNamespace(x=3, y=4, z=0))
    nav = SimpleNamespace(header=header, pose=_pose(3.0, 4.0, 1.0))
    assert point_of(point, CLICK_TYPES[0]) == ("map", 3.0, 4.0)
    assert point_of(nav, CLICK_TYPES[1]) == ("map", 3.0, 4.0)


def test_live_node_does_not_load_the_bag_module() -> None:
    code = (
        "import sys, boir.ros.node, boir.ros.messages; "
        "print([m for m in sys.modules if m.startswith('boir.io.bags') or "
        "m.split('.')[0] in ('rospy', 'rclpy', 'rosbags')])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_belief_label_round_trip_and_old_comma_labels() -> None:
    names = ("door a", "b-2", "c.3")
    label = belief_label(names)
    assert label == "door a|b-2|c.3"
    assert "," not in label  # rostopic echo -p writes unquoted CSV
    assert goal_names_from_label(label, 3) == names
    assert goal_names_from_label(label) == names
    # Labels boir 0.1 wrote: commas, possibly around names that held a '|'.
    assert goal_names_from_label("a,b,c", 3) == ("a", "b", "c")
    assert goal_names_from_label("a,b,c") == ("a", "b", "c")
    assert goal_names_from_label("x|1,y|2", 2) == ("x|1", "y|2")
    assert goal_names_from_label("x|1,y", 2) == ("x|1", "y")


@pytest.mark.parametrize("bad", ["a|b", "a,b", "a\nb", "a\rb"])
def test_goal_names_that_break_the_label_or_the_csv_are_refused(bad: str) -> None:
    with pytest.raises(GoalError, match=r"parameter goals: goal .* contains"):
        check_goal_names([bad, "c"], "parameter goals")
    with pytest.raises(GoalError):
        belief_label(["c", bad])


def test_message_class_gives_the_generated_classes_of_the_table() -> None:
    geometry = pytest.importorskip("geometry_msgs.msg")
    nav = pytest.importorskip("nav_msgs.msg")
    assert message_class("PoseStamped") is geometry.PoseStamped
    assert message_class("geometry_msgs/msg/PoseWithCovarianceStamped") is (
        geometry.PoseWithCovarianceStamped
    )
    assert message_class("Odometry") is nav.Odometry
    assert [message_class(t) for t in CLICK_TYPES] == [geometry.PointStamped, geometry.PoseStamped]
    assert message_class(MAP_TYPE) is nav.OccupancyGrid
    for short, full in POSE_TYPE_NAMES.items():
        assert message_class(short) is message_class(full)


def test_markers_filled_from_the_core_and_deleted_all() -> None:
    viz = pytest.importorskip("visualization_msgs.msg")
    from boir.ros.markers import goal_markers
    from boir.trial import Goal

    sphere, _, text, _ = goal_markers([Goal("a", 1.0, 2.0), Goal("b", 3.0, 4.0)], [1.0, 0.0])
    m = fill_marker(viz.Marker(), sphere, "map")
    assert (m.header.frame_id, m.ns, m.id, m.type, m.action) == (
        "map",
        "boir",
        0,
        viz.Marker.SPHERE,
        viz.Marker.ADD,
    )
    assert (m.pose.position.x, m.pose.position.y, m.pose.orientation.w) == (1.0, 2.0, 1.0)
    assert m.scale.x == m.scale.y == m.scale.z == pytest.approx(1.6)  # 0.4 + 1.2 p at p = 1
    assert (m.color.r, m.color.g, m.color.b, m.color.a) == pytest.approx((0.1, 0.9, 0.1, 1.0))
    t = fill_marker(viz.Marker(), text, "map")
    assert (t.type, t.id, t.text, t.pose.position.z) == (
        viz.Marker.TEXT_VIEW_FACING,
        2,
        "a 100%",
        1.0,
    )
    gone = delete_all_markers(viz.Marker(), "map")
    assert (gone.action, gone.ns, gone.header.frame_id) == (viz.Marker.DELETEALL, "boir", "map")
