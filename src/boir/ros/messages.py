"""ROS messages as boir reads them, shared by the bag reader and the live nodes.

The one table of the message types boir reads (poses, clicks, maps), the frame-id rule and the
conversions from message objects to plain numbers. Everything here works on *duck-typed*
message objects — rospy's and rclpy's generated classes, rosbags' dataclasses, or a
``types.SimpleNamespace`` in a test — so this module imports neither rospy, rclpy nor rosbags.

Examples
--------
>>> from types import SimpleNamespace as NS
>>> msg = NS(header=NS(frame_id="/map"),
...          pose=NS(position=NS(x=1.0, y=2.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0)))
>>> pose_of(msg, "PoseStamped")  # the frame as sent; norm_frame drops ROS 1's leading "/"
('/map', 1.0, 2.0, 0.0)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from boir.errors import MapError
from boir.grid import OccupancyGrid

__all__ = [
    "CLICK_TYPES",
    "DEFAULT_CLICK_TOPICS",
    "MAP_TYPE",
    "POSE_TYPES",
    "POSE_TYPE_NAMES",
    "grid_from_msg",
    "map_info_of",
    "norm_frame",
    "point_of",
    "pose_of",
    "yaw_from_quaternion",
]

#: Pose message types boir reads: short name (the nodes' ``pose_type`` parameter) → full type.
POSE_TYPE_NAMES: dict[str, str] = {
    "PoseWithCovarianceStamped": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "PoseStamped": "geometry_msgs/msg/PoseStamped",
    "Odometry": "nav_msgs/msg/Odometry",
}
#: Pose message types boir reads (full names, as bags store them).
POSE_TYPES: tuple[str, ...] = tuple(POSE_TYPE_NAMES.values())
#: Click message types boir reads: RViz's *Publish Point* and *2D Nav Goal*.
CLICK_TYPES: tuple[str, ...] = ("geometry_msgs/msg/PointStamped", "geometry_msgs/msg/PoseStamped")
#: The map message type.
MAP_TYPE = "nav_msgs/msg/OccupancyGrid"
#: Click topics read by default: RViz's Publish Point and 2D Nav Goal tools.
DEFAULT_CLICK_TOPICS: tuple[str, ...] = ("/clicked_point", "/move_base_simple/goal")


def norm_frame(frame_id: str) -> str:
    """A frame id without its leading ``/`` (ROS 1 tf allowed ``/map``; tf2 and ROS 2 do not).

    Examples
    --------
    >>> norm_frame("/map"), norm_frame("map")
    ('map', 'map')
    """
    return frame_id.lstrip("/")


def _full_type(msgtype: str) -> str:
    return POSE_TYPE_NAMES.get(msgtype, msgtype)


def yaw_from_quaternion(q: Any) -> float:
    """Yaw (rad, about z) of a ``geometry_msgs/Quaternion``-like object with ``x, y, z, w``.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> half = math.sqrt(0.5)
    >>> round(yaw_from_quaternion(SimpleNamespace(x=0.0, y=0.0, z=half, w=half)), 6)
    1.570796
    """
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose_of(msg: Any, msgtype: str) -> tuple[str, float, float, float]:
    """``(frame_id, x_m, y_m, yaw_rad)`` of a pose message of type ``msgtype``.

    ``msgtype`` is a full type (:data:`POSE_TYPES`) or a short name (:data:`POSE_TYPE_NAMES`).
    A ``PoseStamped`` holds the pose in ``msg.pose``; the others in ``msg.pose.pose``.
    Raises ``AttributeError``, ``TypeError`` or ``ValueError`` on a malformed message (the
    caller decides whether that is an error or a dropped message).
    """
    pose = msg.pose if _full_type(msgtype) == "geometry_msgs/msg/PoseStamped" else msg.pose.pose
    return (
        str(msg.header.frame_id),
        float(pose.position.x),
        float(pose.position.y),
        yaw_from_quaternion(pose.orientation),
    )


def point_of(msg: Any, msgtype: str) -> tuple[str, float, float]:
    """``(frame_id, x_m, y_m)`` of a click: a ``PointStamped``, or a ``PoseStamped`` nav goal.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> point_of(NS(header=NS(frame_id="map"), point=NS(x=1, y=2)),
    ...          "geometry_msgs/msg/PointStamped")
    ('map', 1.0, 2.0)
    """
    point = msg.point if msgtype == "geometry_msgs/msg/PointStamped" else msg.pose.position
    return str(msg.header.frame_id), float(point.x), float(point.y)


def map_info_of(msg: Any) -> tuple[int, int, float, float, float, float]:
    """``(width, height, resolution_m, origin_x_m, origin_y_m, origin_yaw_rad)`` of a map."""
    info = msg.info
    return (
        int(info.width),
        int(info.height),
        float(info.resolution),
        float(info.origin.position.x),
        float(info.origin.position.y),
        yaw_from_quaternion(info.origin.orientation),
    )


def grid_from_msg(msg: Any, source: str = "") -> OccupancyGrid:
    """An :class:`~boir.grid.OccupancyGrid` from a ``nav_msgs/OccupancyGrid``-like object.

    The object needs ``info.width``, ``info.height``, ``info.resolution``,
    ``info.origin.position.{x,y}``, ``info.origin.orientation.{x,y,z,w}`` and ``data``.

    Raises
    ------
    MapError
        The object is not an OccupancyGrid message, or its data do not fit its info.
    """
    where = source or "OccupancyGrid message"
    try:
        width, height, resolution, ox, oy, yaw = map_info_of(msg)
        data = np.asarray(msg.data)
    except (AttributeError, TypeError, ValueError, OverflowError) as err:
        raise MapError(f"{where}: not an OccupancyGrid message: {err}") from err
    return OccupancyGrid.from_flat(data, width, height, resolution, ox, oy, yaw, where)
