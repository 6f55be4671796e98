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

import importlib
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from boir.errors import GoalError, MapError
from boir.geometry.grid import OccupancyGrid

__all__ = [
    "CLICK_TYPES",
    "DEFAULT_CLICK_TOPICS",
    "GOAL_LABEL_SEPARATOR",
    "MAP_TYPE",
    "MARKER_NAMESPACE",
    "POSE_TYPES",
    "POSE_TYPE_NAMES",
    "belief_label",
    "check_goal_names",
    "delete_all_markers",
    "fill_marker",
    "goal_names_from_label",
    "grid_from_msg",
    "map_info_of",
    "message_class",
    "norm_frame",
    "origin_of",
    "point_of",
    "pose_of",
    "transform_pose_2d",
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
#: The namespace of boir's RViz markers.
MARKER_NAMESPACE = "boir"
#: Click topics read by default: RViz's Publish Point and 2D Nav Goal tools.
DEFAULT_CLICK_TOPICS: tuple[str, ...] = ("/clicked_point", "/move_base_simple/goal")


#: Separates the goal names in a belief's layout label (``"a|b|c"``). Not a comma:
#: ``rostopic echo -p`` writes CSV without quoting, so commas would split the label into columns.
GOAL_LABEL_SEPARATOR = "|"
# What a goal name must not hold: the separator, and what splits a CSV field or line.
_FORBIDDEN_IN_NAMES = (GOAL_LABEL_SEPARATOR, ",", "\n", "\r")


def check_goal_names(names: Sequence[str], where: str = "goal names") -> tuple[str, ...]:
    """``names`` as a tuple if every one fits in a belief label and in ``rostopic echo -p``'s CSV.

    Raises
    ------
    GoalError
        Naming the goal and the character it must not contain (``|``, ``,`` or a line break).

    Examples
    --------
    >>> check_goal_names(["door a", "door b"])
    ('door a', 'door b')
    >>> check_goal_names(["a|b", "c"])
    Traceback (most recent call last):
    ...
    boir.errors.GoalError: goal names: goal 'a|b' contains '|'; a goal name must not contain \
'|' (it separates the names in the belief's layout label), ',' or a line break (they break \
the CSV of rostopic echo -p)
    """
    out = tuple(str(n) for n in names)
    for name in out:
        bad = next((c for c in _FORBIDDEN_IN_NAMES if c in name), None)
        if bad is not None:
            raise GoalError(
                f"{where}: goal {name!r} contains {bad!r}; a goal name must not contain "
                f"{GOAL_LABEL_SEPARATOR!r} (it separates the names in the belief's layout "
                "label), ',' or a line break (they break the CSV of rostopic echo -p)"
            )
    return out


def belief_label(names: Sequence[str]) -> str:
    """The layout label of a belief over ``names``: joined by :data:`GOAL_LABEL_SEPARATOR`.

    Raises :class:`~boir.errors.GoalError` (:func:`check_goal_names`) for a name that would
    not survive the label or ``rostopic echo -p``.

    Examples
    --------
    >>> belief_label(["a", "b", "c"])
    'a|b|c'
    """
    return GOAL_LABEL_SEPARATOR.join(check_goal_names(names))


def goal_names_from_label(label: str, size: int | None = None) -> tuple[str, ...]:
    """The goal names of a belief's layout label, as :func:`belief_label` or older boir wrote it.

    boir 0.1 joined the names with commas (``"a,b,c"``); bags it wrote are still read. A
    label is read as the current form if splitting it at :data:`GOAL_LABEL_SEPARATOR` gives
    ``size`` names (the layout's dimension size; any number if None) none of which holds a
    comma — a current name cannot — and as the comma form otherwise.

    Examples
    --------
    >>> goal_names_from_label("a|b|c", 3), goal_names_from_label("a,b,c", 3)
    (('a', 'b', 'c'), ('a', 'b', 'c'))
    >>> goal_names_from_label("x|1,y|2", 2)  # two old names that held a '|'
    ('x|1', 'y|2')
    """
    text = str(label)
    parts = tuple(text.split(GOAL_LABEL_SEPARATOR))
    if (size is None or len(parts) == size) and not any("," in p for p in parts):
        return parts
    return tuple(text.split(","))


def norm_frame(frame_id: str) -> str:
    """A frame id without its leading ``/`` (ROS 1 tf allowed ``/map``; tf2 and ROS 2 do not).

    Examples
    --------
    >>> norm_frame("/map"), norm_frame("map")
    ('map', 'map')
    """
    return frame_id.lstrip("/")


def transform_pose_2d(
    x_m: float, y_m: float, yaw_rad: float, frame: tuple[float, float, float]
) -> tuple[float, float, float]:
    """A planar pose given in a frame whose origin is ``frame = (x, y, yaw)`` in the target frame.

    ``(x0 + cos θ·x − sin θ·y, y0 + sin θ·x + cos θ·y, yaw + θ)`` with ``(x0, y0, θ) = frame``,
    the yaw wrapped into [-π, π]. The bag reader's fixed transforms and the nodes' tf lookups
    both use it.

    Examples
    --------
    >>> x, y, yaw = transform_pose_2d(1.0, 0.0, 0.0, (10.0, 5.0, math.pi / 2))
    >>> round(x, 9), round(y, 9), round(yaw, 9)
    (10.0, 6.0, 1.570796327)
    """
    fx, fy, fyaw = frame
    c, s = math.cos(fyaw), math.sin(fyaw)
    yaw = math.remainder(yaw_rad + fyaw, 2 * math.pi)
    return fx + c * x_m - s * y_m, fy + s * x_m + c * y_m, yaw


def _full_type(msgtype: str) -> str:
    return POSE_TYPE_NAMES.get(msgtype, msgtype)


def message_class(msgtype: str) -> Any:
    """The generated class of ``msgtype`` in the ROS binding on the path (rospy's or rclpy's).

    ``msgtype`` is a full type (``geometry_msgs/msg/PoseStamped``) or a short pose name
    (:data:`POSE_TYPE_NAMES`); both ROS 1 and ROS 2 generate it as
    ``geometry_msgs.msg.PoseStamped``, so the nodes subscribe with the types of this table.

    Raises
    ------
    ImportError
        The message package is not installed (``AttributeError`` if it lacks the type).
    """
    package, _, name = _full_type(msgtype).partition("/msg/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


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


def origin_of(msg: Any) -> tuple[float, float, float]:
    """``(x_m, y_m, yaw_rad)`` of a ``geometry_msgs/TransformStamped`` (a tf lookup's answer).

    The planar origin of the transform's child frame in its parent frame, as
    :func:`transform_pose_2d` takes it.

    Examples
    --------
    >>> from types import SimpleNamespace as NS
    >>> origin_of(NS(transform=NS(translation=NS(x=1, y=2, z=0),
    ...                           rotation=NS(x=0.0, y=0.0, z=0.0, w=1.0))))
    (1.0, 2.0, 0.0)
    """
    tr = msg.transform
    return float(tr.translation.x), float(tr.translation.y), yaw_from_quaternion(tr.rotation)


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


def fill_marker(marker: Any, spec: Any, frame_id: str) -> Any:
    """Fill a new ``visualization_msgs/Marker`` from a :class:`boir.ros.records.MarkerOut`.

    An ``ADD`` of a sphere (``spec.kind == "sphere"``) or a text facing the viewer in
    ``frame_id``, namespace :data:`MARKER_NAMESPACE`. The stamp and the lifetime, whose types
    differ between rospy and rclpy, are the caller's. Returns ``marker``.
    """
    marker.header.frame_id = frame_id
    marker.ns = MARKER_NAMESPACE
    marker.id = spec.marker_id
    marker.type = marker.SPHERE if spec.kind == "sphere" else marker.TEXT_VIEW_FACING
    marker.action = marker.ADD
    marker.pose.position.x = spec.x_m
    marker.pose.position.y = spec.y_m
    marker.pose.position.z = spec.z_m
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = spec.scale_m
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = spec.rgba
    marker.text = spec.text
    return marker


def delete_all_markers(marker: Any, frame_id: str) -> Any:
    """Make a new ``visualization_msgs/Marker`` the ``DELETEALL`` of boir's markers; returns it."""
    marker.header.frame_id = frame_id
    marker.ns = MARKER_NAMESPACE
    marker.action = marker.DELETEALL
    return marker


def grid_from_msg(msg: Any, source: str = "") -> OccupancyGrid:
    """An :class:`~boir.geometry.grid.OccupancyGrid` from a ``nav_msgs/OccupancyGrid``-like object.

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
