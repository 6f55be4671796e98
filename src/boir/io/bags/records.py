"""Plain data of the bag layer: fixed transforms, what a bag holds, trials made from bags."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from boir.errors import ParameterError
from boir.geometry.grid import OccupancyGrid
from boir.ros.messages import norm_frame, transform_pose_2d
from boir.trial import FloatArray, Goal, IntArray, Trial

__all__ = [
    "BagClick",
    "BagGoalSet",
    "BagMap",
    "BagRecording",
    "BagTrial",
    "FixedTransform",
    "RecordedBeliefs",
]


@dataclass(frozen=True)
class FixedTransform:
    """A fixed pose of a frame in the map frame: ``map_T_frame``.

    A pose ``(x, y, yaw)`` in ``frame_id`` is ``(x0 + cos θ·x − sin θ·y, y0 + sin θ·x +
    cos θ·y, yaw + θ)`` in the map frame, with ``(x0, y0, θ) = (x_m, y_m, yaw_rad)``.

    Examples
    --------
    >>> t = FixedTransform("odom", 0.0, 0.0, math.pi / 2)
    >>> [round(v, 6) for v in t.apply(1.0, 0.0, 0.0)]
    [0.0, 1.0, 1.570796]
    """

    frame_id: str
    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        if not norm_frame(self.frame_id):
            raise ParameterError("transform: the frame id must not be empty")
        object.__setattr__(self, "frame_id", norm_frame(self.frame_id))
        for name in ("x_m", "y_m", "yaw_rad"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ParameterError(
                    f"transform {self.frame_id}: {name} must be a finite number, got {value!r}"
                )

    @classmethod
    def parse(cls, text: str) -> FixedTransform:
        """Parse ``FRAME:X,Y,YAW`` (metres, metres, radians), as ``--transform`` takes it."""
        frame, sep, rest = text.partition(":")
        parts = rest.split(",")
        if not sep or len(parts) != 3:
            raise ParameterError(
                f"transform {text!r}: expected FRAME:X,Y,YAW, e.g. odom:1.5,-2.0,0.0"
            )
        try:
            x, y, yaw = (float(p) for p in parts)
        except ValueError:
            raise ParameterError(f"transform {text!r}: X, Y and YAW must be numbers") from None
        return cls(frame, x, y, yaw)

    def apply(self, x_m: float, y_m: float, yaw_rad: float) -> tuple[float, float, float]:
        """The pose in the map frame."""
        return transform_pose_2d(x_m, y_m, yaw_rad, (self.x_m, self.y_m, self.yaw_rad))


@dataclass(frozen=True)
class BagClick:
    """A click recorded in a bag: a map point at a record time."""

    stamp_ns: int
    x_m: float
    y_m: float
    topic: str


@dataclass(frozen=True)
class BagGoalSet:
    """A goal set recorded in a bag (a ``~goals`` message): it replaces the goals, by name."""

    stamp_ns: int
    goals: tuple[Goal, ...]
    topic: str


@dataclass(frozen=True)
class BagMap:
    """A map recorded in a bag (or read from a file, ``stamp_ns`` 0)."""

    stamp_ns: int
    grid: OccupancyGrid


@dataclass(frozen=True)
class BagRecording:
    """What :func:`read_bag` found, as plain data."""

    #: The bag path.
    source: str
    #: The bag's ROS version, 1 or 2.
    ros_version: int
    #: The storage format: ``"rosbag1"``, ``"sqlite3"`` or ``"mcap"``.
    storage: str
    pose_topic: str
    #: Record times of the pose messages, nanoseconds, non-decreasing, shape (P,).
    pose_stamps_ns: IntArray
    #: ``x_m, y_m, yaw_rad`` in the map frame, shape (P, 3).
    poses: FloatArray
    #: Map messages in record order (empty when the map topic was not read).
    maps: tuple[BagMap, ...] = ()
    #: Click messages in record order, in the map frame.
    clicks: tuple[BagClick, ...] = ()
    #: Goal sets from the goals topic in record order (usable ones only), in the map frame.
    goal_sets: tuple[BagGoalSet, ...] = ()


@dataclass(frozen=True)
class BagTrial:
    """A trial made from a bag, with the record time of each step (for writing beliefs back).

    ``grid`` is the map of the last step. ``goals`` holds every goal the trial has, in its
    ``goal_names`` order, each as it was when last in the set.
    """

    trial: Trial
    stamps_ns: IntArray
    grid: OccupancyGrid
    goals: tuple[Goal, ...] = ()


@dataclass(frozen=True)
class RecordedBeliefs:
    """Beliefs read back from a bag written by :func:`write_belief_bag`."""

    stamps_ns: IntArray
    goal_names: tuple[str, ...]
    probabilities: FloatArray
    most_probable: tuple[str, ...] = field(default=())
    #: The goals each belief message names, when the goal set changed during the bag; then
    #: ``goal_names`` holds every goal in order of first appearance and ``probabilities`` is 0
    #: for the goals a message does not name. Empty when every message names the same goals.
    names_per_step: tuple[tuple[str, ...], ...] = field(default=())
