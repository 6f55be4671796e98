"""What a node and its core exchange, as plain data: messages in (poses, clicks, maps), beliefs
and markers out, and the log sinks the core writes to."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any, Protocol

import numpy as np

from boir.geometry.grid import OccupancyGrid
from boir.ros.messages import (
    POSE_TYPE_NAMES,
    belief_label,
)
from boir.stream import Observe
from boir.trial import Goal

#: Pose message types a node can subscribe to (short names, as the ``pose_type`` parameter).
POSE_TYPES: tuple[str, ...] = tuple(POSE_TYPE_NAMES)

#: ``(grid, goals) -> observe``: builds the pose observer of a map (runs on the worker thread).
ObserverFactory = Callable[[OccupancyGrid, Sequence[Goal]], Observe]

#: ``(target_frame, source_frame, t_s) -> (x_m, y_m, yaw_rad)`` of the source frame's origin in
#: the target frame, or None when the transform is not known (tf's ``lookup_transform``).
TransformLookup = Callable[[str, str, float], "tuple[float, float, float] | None"]


class LogSink(Protocol):
    """Where the core logs: rospy's and rclpy's loggers are adapted to this."""

    def info(self, message: str) -> None:
        """Log at info level."""

    def warning(self, message: str) -> None:
        """Log at warning level."""

    def error(self, message: str) -> None:
        """Log at error level."""


class FunctionLog:
    """A :class:`LogSink` made of three functions that each log one message.

    The nodes adapt rospy (``loginfo``, ``logwarn``, ``logerr``) and rclpy loggers with it.
    """

    def __init__(
        self,
        info: Callable[[str], object],
        warning: Callable[[str], object],
        error: Callable[[str], object],
    ) -> None:
        self._levels = (info, warning, error)

    def info(self, message: str) -> None:
        """Log at info level."""
        self._levels[0](message)

    def warning(self, message: str) -> None:
        """Log at warning level."""
        self._levels[1](message)

    def error(self, message: str) -> None:
        """Log at error level."""
        self._levels[2](message)


class PythonLog(FunctionLog):
    """A :class:`LogSink` over a :mod:`logging` logger (the default, and for tests)."""

    def __init__(self, logger: logging.Logger | None = None) -> None:
        self.logger = logger or logging.getLogger("boir.ros")
        super().__init__(
            partial(self.logger.info, "%s"),
            partial(self.logger.warning, "%s"),
            partial(self.logger.error, "%s"),
        )


# ---- messages as plain data ----------------------------------------------------------------


@dataclass(frozen=True)
class _StampedPoint:
    """What a pose and a click share: a time (s) and a map point (m); each adds its own fields,
    then ``frame_id`` (``""`` means the map frame)."""

    t_s: float
    x_m: float
    y_m: float


@dataclass(frozen=True)
class PoseIn(_StampedPoint):
    """A robot pose: ``geometry_msgs/PoseWithCovarianceStamped``, ``PoseStamped`` or Odometry."""

    yaw_rad: float
    frame_id: str = ""


@dataclass(frozen=True)
class ClickIn(_StampedPoint):
    """An operator click: a map point (``PointStamped`` or a ``PoseStamped`` nav goal)."""

    frame_id: str = ""


@dataclass(frozen=True)
class MapIn:
    """A ``nav_msgs/OccupancyGrid``: flat row-major data from the lower-left cell, and its info."""

    data: Sequence[int] | np.ndarray[Any, Any]
    width: int
    height: int
    resolution_m: float
    origin_x_m: float = 0.0
    origin_y_m: float = 0.0
    origin_yaw_rad: float = 0.0
    frame_id: str = "map"
    t_s: float = math.nan


@dataclass(frozen=True)
class MarkerOut:
    """One RViz marker: a sphere per goal sized and coloured by its probability, or its label.

    ``kind`` is ``"sphere"`` or ``"text"``; ``rgba`` components are in 0..1.
    """

    marker_id: int
    kind: str
    goal_name: str
    x_m: float
    y_m: float
    z_m: float
    scale_m: float
    rgba: tuple[float, float, float, float]
    text: str = ""


@dataclass(frozen=True)
class BeliefOut:
    """What a node publishes after an update."""

    t_s: float
    goal_names: tuple[str, ...]
    probabilities: tuple[float, ...]
    most_probable: str
    markers: tuple[MarkerOut, ...] = ()

    @property
    def layout_label(self) -> str:
        """The goal names as the ``Float32MultiArray`` layout label (``"a|b|c"``).

        Joined by :data:`boir.ros.messages.GOAL_LABEL_SEPARATOR`, not commas, so that
        ``rostopic echo -p`` keeps the label in one CSV column.
        """
        return belief_label(self.goal_names)
