"""Tests of boir.ros.messages: the message table and duck-typed message parsing."""

from __future__ import annotations

import math
import subprocess
import sys
from types import SimpleNamespace

import pytest

from boir.errors import MapError
from boir.ros.messages import (
    CLICK_TYPES,
    POSE_TYPE_NAMES,
    POSE_TYPES,
    grid_from_msg,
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
    from boir.ros import core

    assert (
        core.POSE_TYPES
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
        "import sys, boir.ros.core, boir.ros.messages; "
        "print([m for m in sys.modules if m.startswith('boir.io.bags') or "
        "m.split('.')[0] in ('rospy', 'rclpy', 'rosbags')])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
