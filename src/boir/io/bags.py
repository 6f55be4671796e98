"""ROS bags in and out: poses, maps and clicks → :class:`~boir.trial.Trial`; beliefs → a bag.

Reads ROS 1 bags (``.bag``) and ROS 2 bags (a folder with ``metadata.yaml``; sqlite3 or MCAP
storage) with `rosbags <https://gitlab.com/ternaris/rosbags>`_, a pure-Python library installed
by the ``bag`` extra (``pip install 'boir[bag]'``). rosbags is imported inside the functions,
so ``import boir`` never pulls it in.

What is read
------------
* **Poses** from one topic (``/amcl_pose`` by default) of type
  ``geometry_msgs/msg/PoseWithCovarianceStamped``, ``geometry_msgs/msg/PoseStamped`` or
  ``nav_msgs/msg/Odometry``.
* **Maps** from ``nav_msgs/msg/OccupancyGrid`` messages (``/map``); each step uses the latest
  map recorded at or before it. A map file (``boir.io.mapfile.read_map``) can replace them.
* **Clicks** from ``geometry_msgs/msg/PointStamped`` (``/clicked_point``, RViz's *Publish
  Point*) and ``geometry_msgs/msg/PoseStamped`` (``/move_base_simple/goal``, RViz's *2D Nav
  Goal*). A click selects the nearest goal within ``click_radius_m`` (4 m, as the authors' node)
  and takes effect at the first step at or after it, as in :class:`boir.stream.StreamingRecognizer`.

Times are the bags' record (log) times, so poses, maps and clicks are ordered as the recorder saw
them, even when header stamps come from another clock.

Frames: every pose, click and map must be in the map frame (``map`` by default; a leading ``/``
is ignored). A pose in another frame is an error unless a :class:`FixedTransform` for that frame
is given. An empty ``frame_id`` is taken to be the map frame, with a warning.

This module builds Trials and writes arrays; it knows nothing of recognisers. ``boir recognize``
composes the two (:mod:`boir.cli.bags`).

Examples
--------
>>> FixedTransform.parse("odom:1.0,2.0,0.0").apply(0.5, 0.0, 0.0)
(1.5, 2.0, 0.0)
"""

from __future__ import annotations

import logging
import math
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from boir.errors import BagError, MissingExtraError, OutputError, ParameterError, TruthError
from boir.grid import OccupancyGrid, yaw_from_quaternion
from boir.trial import Click, FloatArray, Goal, IntArray, Observations, StepObservation, Trial

__all__ = [
    "CLICK_TYPES",
    "DEFAULT_CLICK_TOPICS",
    "MAP_TYPE",
    "MAX_RATE_HZ",
    "MAX_SAMPLED_STEPS",
    "POSE_TYPES",
    "BagClick",
    "BagMap",
    "BagRecording",
    "BagTrial",
    "FixedTransform",
    "ObserverFactory",
    "RecordedBeliefs",
    "bag_to_trial",
    "check_belief_bag_target",
    "check_click_radius",
    "check_rate",
    "check_topic_names",
    "make_observer_factory",
    "read_bag",
    "read_beliefs",
    "require_rosbags",
    "sample_poses",
    "write_belief_bag",
]

_log = logging.getLogger(__name__)

#: Pose message types boir reads.
POSE_TYPES: tuple[str, ...] = (
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "geometry_msgs/msg/PoseStamped",
    "nav_msgs/msg/Odometry",
)
#: Click message types boir reads.
CLICK_TYPES: tuple[str, ...] = ("geometry_msgs/msg/PointStamped", "geometry_msgs/msg/PoseStamped")
#: The map message type.
MAP_TYPE = "nav_msgs/msg/OccupancyGrid"
#: Click topics read by default: RViz's Publish Point and 2D Nav Goal tools.
DEFAULT_CLICK_TOPICS: tuple[str, ...] = ("/clicked_point", "/move_base_simple/goal")

#: Builds an observer ``(x_m, y_m, yaw_rad) -> StepObservation`` for a map and a goal set.
ObserverFactory = Callable[
    [OccupancyGrid, Sequence[Goal]], Callable[[float, float, float], StepObservation]
]

_NS_PER_S = 1_000_000_000

#: The highest sampling rate (Hz) of ``--rate`` / ``rate_hz``, for bags and for the nodes' timers.
#: Pose topics run at 5-100 Hz; sampling faster only repeats poses.
MAX_RATE_HZ = 1000.0
#: The most steps fixed-rate sampling may make from one bag (69 hours at 4 Hz). Every step holds
#: an observation of every goal, so more would exhaust memory rather than help.
MAX_SAMPLED_STEPS = 1_000_000

# File suffixes that name a bag file (ROS 1) or a ROS 2 storage file, never a ROS 2 bag folder.
_FILE_SUFFIXES = {".bag": "a ROS 1 bag file", ".mcap": "an MCAP file", ".db3": "a sqlite3 file"}


def require_rosbags() -> None:
    """Raise :class:`MissingExtraError` unless rosbags can be imported."""
    try:
        import rosbags  # noqa: F401
    except ImportError as err:
        raise MissingExtraError(
            "reading and writing ROS bags needs rosbags; install it with pip install 'boir[bag]'"
        ) from err


def check_rate(rate_hz: float, name: str = "rate_hz (--rate)") -> float:
    """``rate_hz`` as a float if it is a positive, finite rate of at most :data:`MAX_RATE_HZ`.

    Raises
    ------
    ParameterError
        Naming ``name``, the value and the limit.

    Examples
    --------
    >>> check_rate(4)
    4.0
    >>> check_rate(2000)
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: rate_hz (--rate): expected a rate of at most 1000 Hz, got 2000
    """
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, (int, float)):
        raise ParameterError(f"{name}: expected a positive number of Hz, got {rate_hz!r}")
    rate = float(rate_hz)
    if not (math.isfinite(rate) and rate > 0):
        raise ParameterError(f"{name}: expected a positive number of Hz, got {rate_hz!r}")
    if rate > MAX_RATE_HZ:
        raise ParameterError(
            f"{name}: expected a rate of at most {MAX_RATE_HZ:g} Hz, got {rate_hz!r}"
        )
    return rate


def check_click_radius(click_radius_m: float, name: str = "click_radius_m") -> float:
    """``click_radius_m`` as a float if it is a positive, finite distance (as the stream checks).

    Examples
    --------
    >>> check_click_radius(-1.0)
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: click_radius_m: expected a positive distance, got -1.0
    """
    if (
        isinstance(click_radius_m, bool)
        or not isinstance(click_radius_m, (int, float))
        or not (math.isfinite(click_radius_m) and click_radius_m > 0)
    ):
        raise ParameterError(f"{name}: expected a positive distance, got {click_radius_m!r}")
    return float(click_radius_m)


# ---- plain data ----------------------------------------------------------------------------


def _norm_frame(frame_id: str) -> str:
    # ROS 1 tf allowed a leading slash ("/map"); tf2 and ROS 2 do not. Treat both as the same.
    return frame_id.lstrip("/")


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
        if not _norm_frame(self.frame_id):
            raise ParameterError("transform: the frame id must not be empty")
        object.__setattr__(self, "frame_id", _norm_frame(self.frame_id))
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
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        yaw = math.remainder(yaw_rad + self.yaw_rad, 2 * math.pi)
        return (self.x_m + c * x_m - s * y_m, self.y_m + s * x_m + c * y_m, yaw)


@dataclass(frozen=True)
class BagClick:
    """A click recorded in a bag: a map point at a record time."""

    stamp_ns: int
    x_m: float
    y_m: float
    topic: str


@dataclass(frozen=True)
class BagMap:
    """A map recorded in a bag (or read from a file, ``stamp_ns`` 0)."""

    stamp_ns: int
    grid: OccupancyGrid


@dataclass(frozen=True)
class BagRecording:
    """What :func:`read_bag` found, as plain data.

    Attributes
    ----------
    source : str
        The bag path.
    ros_version : int
        1 or 2.
    storage : str
        ``"rosbag1"``, ``"sqlite3"`` or ``"mcap"``.
    pose_topic : str
    pose_stamps_ns : ndarray of int64, shape (P,)
        Record times of the pose messages, nanoseconds, non-decreasing.
    poses : ndarray, shape (P, 3)
        ``x_m, y_m, yaw_rad`` in the map frame.
    maps : tuple of BagMap
        Map messages in record order (empty when the map topic was not read).
    clicks : tuple of BagClick
        Click messages in record order, in the map frame.
    """

    source: str
    ros_version: int
    storage: str
    pose_topic: str
    pose_stamps_ns: IntArray
    poses: FloatArray
    maps: tuple[BagMap, ...] = ()
    clicks: tuple[BagClick, ...] = ()


@dataclass(frozen=True)
class BagTrial:
    """A trial made from a bag, with the record time of each step (for writing beliefs back).

    ``grid`` is the map of the last step.
    """

    trial: Trial
    stamps_ns: IntArray
    grid: OccupancyGrid


# ---- reading ---------------------------------------------------------------------------------


def _storage_of(path: Path) -> tuple[int, str]:
    if path.is_file() and path.suffix == ".bag":
        return 1, "rosbag1"
    meta = path / "metadata.yaml"
    if path.is_dir() and meta.is_file():
        try:
            doc = yaml.safe_load(meta.read_text(encoding="utf-8"))
            storage = str(doc["rosbag2_bagfile_information"]["storage_identifier"])
        except (OSError, yaml.YAMLError, KeyError, TypeError) as err:
            raise BagError(f"{path}: cannot read metadata.yaml ({err})") from err
        return 2, storage
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    raise BagError(
        f"{path}: not a ROS bag (expected a ROS 1 .bag file or a ROS 2 bag folder "
        "with metadata.yaml)"
    )


@contextmanager
def _open_reader(path: Path) -> Iterator[Any]:
    require_rosbags()
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    version, _ = _storage_of(path)
    store = get_typestore(Stores.ROS1_NOETIC if version == 1 else Stores.ROS2_HUMBLE)
    try:
        reader = AnyReader([path], default_typestore=store)
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError, IndexError, TypeError) as err:
        # rosbags raises many kinds of error on a damaged bag; all mean the same here.
        raise BagError(f"{path}: cannot open the bag ({type(err).__name__}: {err})") from err
    try:
        yield reader
    finally:
        reader.close()


def _pose_of(msg: Any, msgtype: str) -> tuple[str, float, float, float]:
    pose = msg.pose if msgtype == "geometry_msgs/msg/PoseStamped" else msg.pose.pose
    return (
        str(msg.header.frame_id),
        float(pose.position.x),
        float(pose.position.y),
        yaw_from_quaternion(pose.orientation),
    )


def _point_of(msg: Any, msgtype: str) -> tuple[str, float, float]:
    point = msg.point if msgtype == "geometry_msgs/msg/PointStamped" else msg.pose.position
    return str(msg.header.frame_id), float(point.x), float(point.y)


class _FrameCheck:
    """Maps frame ids to the map frame, or raises naming the topic."""

    def __init__(self, map_frame: str, transforms: Sequence[FixedTransform]) -> None:
        self.map_frame = _norm_frame(map_frame)
        self.transforms = {t.frame_id: t for t in transforms}
        self._warned: set[str] = set()

    def transform(self, topic: str, frame_id: str) -> FixedTransform | None:
        frame = _norm_frame(frame_id)
        if frame == self.map_frame:
            return None
        if not frame:
            if topic not in self._warned:
                _log.warning(
                    "%s: messages have an empty frame_id; taking them to be in the map frame %r",
                    topic,
                    self.map_frame,
                )
                self._warned.add(topic)
            return None
        if frame in self.transforms:
            return self.transforms[frame]
        raise BagError(
            f"topic {topic}: messages are in frame {frame!r}, not in the map frame "
            f"{self.map_frame!r}; give a fixed transform for {frame!r} "
            f"(--transform {frame}:X,Y,YAW) or the right --map-frame"
        )


def _check_type(topic: str, found: str, allowed: Sequence[str], role: str) -> None:
    if found not in allowed:
        raise BagError(
            f"topic {topic}: message type {found} cannot be read as {role}; "
            f"expected one of {', '.join(allowed)}"
        )


def read_bag(
    path: str | Path,
    *,
    pose_topic: str = "/amcl_pose",
    map_topic: str | None = "/map",
    click_topics: Sequence[str] = DEFAULT_CLICK_TOPICS,
    map_frame: str = "map",
    transforms: Sequence[FixedTransform] = (),
) -> BagRecording:
    """Read poses, maps and clicks from a ROS 1 or ROS 2 bag.

    Parameters
    ----------
    path : str or Path
        A ROS 1 ``.bag`` file or a ROS 2 bag folder (sqlite3 or MCAP).
    pose_topic : str
        Topic of the robot pose (see :data:`POSE_TYPES`).
    map_topic : str or None
        Topic of ``nav_msgs/msg/OccupancyGrid`` maps; None to read no map (a map file is used).
    click_topics : sequence of str
        Topics of operator clicks (:data:`CLICK_TYPES`); topics absent from the bag are skipped.
    map_frame : str
        The frame goals and maps are in.
    transforms : sequence of FixedTransform
        Fixed poses of other frames in the map frame, for poses and clicks recorded in them.

    Returns
    -------
    BagRecording

    Raises
    ------
    BagError
        The bag is missing, unreadable or empty; the pose topic is absent, empty or of a type
        boir cannot read; the map topic is given but never arrives; a message is in a frame other
        than the map frame without a transform.
    MissingExtraError
        rosbags is not installed.
    """
    bag = Path(path)
    version, storage = _storage_of(bag)
    frames = _FrameCheck(map_frame, transforms)
    with _open_reader(bag) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        if not reader.connections or reader.message_count == 0:
            raise BagError(f"{bag}: the bag is empty (no messages); expected poses on {pose_topic}")
        listing = ", ".join(sorted(topics)) or "none"
        if pose_topic not in topics:
            raise BagError(
                f"{bag}: no topic {pose_topic} for the robot pose; the bag has "
                f"{listing} (choose one with --pose-topic)"
            )
        for c in reader.connections:
            if c.topic == pose_topic:
                _check_type(pose_topic, c.msgtype, POSE_TYPES, "a robot pose")
            elif c.topic == map_topic:
                _check_type(c.topic, c.msgtype, (MAP_TYPE,), "a map")
            elif c.topic in click_topics:
                _check_type(c.topic, c.msgtype, CLICK_TYPES, "a click")
        if map_topic is not None and map_topic not in topics:
            raise BagError(
                f"{bag}: the map topic {map_topic} never arrives (the bag has "
                f"{listing}); record it, or give a map file with --map"
            )
        wanted = [
            c
            for c in reader.connections
            if c.topic == pose_topic or c.topic == map_topic or c.topic in click_topics
        ]
        stamps: list[int] = []
        poses: list[tuple[float, float, float]] = []
        maps: list[BagMap] = []
        clicks: list[BagClick] = []
        bad_poses = 0
        for conn, stamp_ns, raw in reader.messages(connections=wanted):
            try:
                msg = reader.deserialize(raw, conn.msgtype)
            except Exception as err:  # rosbags raises several types on corrupt data
                raise BagError(
                    f"topic {conn.topic}: cannot decode a {conn.msgtype} message "
                    f"at {stamp_ns} ns ({err})"
                ) from err
            if conn.topic == pose_topic:
                frame, x, y, yaw = _pose_of(msg, conn.msgtype)
                if not all(math.isfinite(v) for v in (x, y, yaw)):
                    bad_poses += 1
                    continue
                tf = frames.transform(conn.topic, frame)
                if tf is not None:
                    x, y, yaw = tf.apply(x, y, yaw)
                stamps.append(int(stamp_ns))
                poses.append((x, y, yaw))
            elif conn.topic == map_topic:
                frame = str(msg.header.frame_id)
                if frames.transform(conn.topic, frame) is not None:
                    raise BagError(
                        f"topic {conn.topic}: the map is in frame {frame!r}; boir "
                        f"needs maps in the map frame {frames.map_frame!r}"
                    )
                grid = OccupancyGrid.from_occupancy_grid_msg(
                    msg, source=f"{bag}:{conn.topic}@{stamp_ns}"
                )
                maps.append(BagMap(int(stamp_ns), grid))
            else:
                frame, x, y = _point_of(msg, conn.msgtype)
                if not (math.isfinite(x) and math.isfinite(y)):
                    _log.warning(
                        "%s: click at %d ns has a non-finite point; ignored", conn.topic, stamp_ns
                    )
                    continue
                tf = frames.transform(conn.topic, frame)
                if tf is not None:
                    x, y, _ = tf.apply(x, y, 0.0)
                clicks.append(BagClick(int(stamp_ns), x, y, conn.topic))
    if bad_poses:
        _log.warning("%s: dropped %d pose messages with non-finite values", pose_topic, bad_poses)
    if not poses:
        raise BagError(f"{bag}: topic {pose_topic} holds no usable pose messages")
    if map_topic is not None and not maps:
        raise BagError(
            f"{bag}: the map topic {map_topic} never arrives (no messages); record "
            "it, or give a map file with --map"
        )
    order = np.argsort(np.asarray(stamps, dtype=np.int64), kind="stable")
    return BagRecording(
        source=str(bag),
        ros_version=version,
        storage=storage,
        pose_topic=pose_topic,
        pose_stamps_ns=np.asarray(stamps, dtype=np.int64)[order],
        poses=np.asarray(poses, dtype=np.float64)[order],
        maps=tuple(maps),
        clicks=tuple(clicks),
    )


def sample_poses(
    recording: BagRecording, rate_hz: float | None = None
) -> tuple[IntArray, FloatArray]:
    """Step times (ns) and poses: one step per pose message, or at a fixed rate.

    At a fixed rate, steps fall at ``t0 + k / rate_hz`` from the first pose to the last and each
    takes the latest pose recorded at or before it, as a node on a timer would (the authors'
    node ran at 4 Hz).

    Raises
    ------
    ParameterError
        ``rate_hz`` is not a positive, finite number of at most :data:`MAX_RATE_HZ` Hz, or
        it would make more than :data:`MAX_SAMPLED_STEPS` steps.

    Examples
    --------
    >>> rec = BagRecording("demo", 1, "rosbag1", "/p", np.array([0, 400_000_000, 1_000_000_000]),
    ...                    np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]))
    >>> stamps, poses = sample_poses(rec, rate_hz=4.0)
    >>> stamps.tolist(), poses[:, 0].tolist()
    ([0, 250000000, 500000000, 750000000, 1000000000], [0.0, 0.0, 1.0, 1.0, 2.0])
    """
    stamps, poses = recording.pose_stamps_ns, recording.poses
    if rate_hz is None:
        return stamps.copy(), poses.copy()
    rate = check_rate(rate_hz)
    period_ns = _NS_PER_S / rate
    span_ns = int(stamps[-1]) - int(stamps[0])
    n = math.floor(span_ns / period_ns + 1e-9) + 1
    if n > MAX_SAMPLED_STEPS:
        most = (MAX_SAMPLED_STEPS - 1) * _NS_PER_S / span_ns
        raise ParameterError(
            f"rate_hz (--rate) {rate_hz!r} Hz over the {span_ns / _NS_PER_S:.1f} s of poses "
            f"on {recording.pose_topic} would make {n} steps, more than the limit of "
            f"{MAX_SAMPLED_STEPS} steps; use a rate of at most {most:.4g} Hz, or one step "
            "per pose message (no rate)"
        )
    # (A rate so low that the period overflows to inf gives one step; 0 * inf would be NaN.)
    offsets = np.round(np.arange(n) * period_ns) if n > 1 else np.zeros(1)
    times = int(stamps[0]) + offsets.astype(np.int64)
    index = np.searchsorted(stamps, times, side="right") - 1
    return times, poses[index]


def _nearest_goal(goals: Sequence[Goal], x_m: float, y_m: float, radius_m: float) -> int | None:
    d = [math.hypot(g.x - x_m, g.y - y_m) for g in goals]
    k = int(np.argmin(d))
    return k if d[k] <= radius_m else None


def make_observer_factory(costmap: str = "ros", metric: str = "cost") -> ObserverFactory:
    """The observer boir uses on real maps: path-length fields of every goal.

    Parameters
    ----------
    costmap : {"ros", "erl"}
        ``costmap_2d`` defaults, or the paper's experiment (:data:`boir.grid.ERL_COSTMAP`).
    metric : str
        Path metric (``"cost"``, ``"geodesic"``, ``"euclidean"``; see :mod:`boir.fields`).
    """
    from boir.fields import GoalFields
    from boir.grid import ERL_COSTMAP, CostmapParams
    from boir.observe import Observer

    if costmap not in ("ros", "erl"):
        raise ParameterError(f"costmap {costmap!r}: expected 'ros' or 'erl'")
    params = ERL_COSTMAP if costmap == "erl" else CostmapParams()

    def factory(
        grid: OccupancyGrid, goals: Sequence[Goal]
    ) -> Callable[[float, float, float], StepObservation]:
        fields = GoalFields.build(grid, goals, params, metric=metric)
        return Observer(goals, fields).step

    return factory


def _truth(
    truth: Sequence[str] | None,
    goals: Sequence[Goal],
    clicks: Sequence[Click],
    last_pose: npt.NDArray[np.float64],
    where: str,
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    names = [g.name for g in goals]
    if not truth:
        # Without a stated truth, the goal the robot ended nearest to is the goal it drove to.
        final = int(np.argmin([math.hypot(g.x - last_pose[0], g.y - last_pose[1]) for g in goals]))
        return (final,), ()
    try:
        sequence = tuple(names.index(n) for n in truth)
    except ValueError:
        bad = next(n for n in truth if n not in names)
        raise TruthError(
            f"{where}: truth names goal {bad!r}; the goals are {', '.join(names)}"
        ) from None
    # The true goal changes where the operator clicks the next goal of the sequence (as in the
    # recordings, where later clicks coincide with the changes).
    changes: list[int] = []
    k = 1
    for click in clicks:
        if (
            k < len(sequence)
            and click.goal == sequence[k]
            and click.step > 0
            and (not changes or click.step > changes[-1])
        ):
            changes.append(click.step)
            k += 1
    if k < len(sequence):
        raise TruthError(
            f"{where}: truth {'>'.join(truth)} has {len(sequence) - 1} changes but "
            f"only {k - 1} clicks select the next goal in order; the change steps "
            "come from the clicks"
        )
    return sequence, tuple(changes)


def bag_to_trial(
    recording: BagRecording,
    goals: Sequence[Goal],
    *,
    grid: OccupancyGrid | None = None,
    rate_hz: float | None = None,
    click_radius_m: float = 4.0,
    truth: Sequence[str] | None = None,
    scenario: str = "bag",
    trial: int = 1,
    observer_factory: ObserverFactory | None = None,
) -> BagTrial:
    """Make a :class:`~boir.trial.Trial` from a bag's poses, maps and clicks.

    Parameters
    ----------
    recording : BagRecording
        From :func:`read_bag`.
    goals : sequence of Goal
        The goal set, in the map frame.
    grid : OccupancyGrid, optional
        A map to use instead of the bag's maps.
    rate_hz : float, optional
        Sample at a fixed rate (see :func:`sample_poses`; at most :data:`MAX_RATE_HZ` Hz and
        :data:`MAX_SAMPLED_STEPS` steps); one step per pose message if omitted.
    click_radius_m : float
        A click selects the nearest goal within this distance (positive, finite); farther
        clicks are ignored.
    truth : sequence of str, optional
        The true goal names in order. Changes happen at the clicks that select the next goal.
        Default: the goal nearest the last pose, for the whole trial.
    scenario, trial : str, int
        Labels of the trial.
    observer_factory : callable, optional
        ``(grid, goals) -> observe``; default :func:`make_observer_factory` ``()``.

    Returns
    -------
    BagTrial
        The trial (times from its first step, poses kept), the record time of each step and
        the last step's map.

    Raises
    ------
    ParameterError
        ``rate_hz`` or ``click_radius_m`` is not a positive, finite number, or the rate is too
        high (:func:`check_rate`, :data:`MAX_SAMPLED_STEPS`).
    BagError
        No map (neither a grid nor map messages), or no step after the first map.
    """
    goals = tuple(goals)
    click_radius_m = check_click_radius(click_radius_m)
    factory = observer_factory or make_observer_factory()
    stamps, poses = sample_poses(recording, rate_hz)
    maps = [BagMap(0, grid)] if grid is not None else list(recording.maps)
    if not maps:
        raise BagError(f"{recording.source}: no map; give a map file or record a map topic")
    map_stamps = np.asarray([m.stamp_ns for m in maps], dtype=np.int64)
    if grid is None:
        which = np.searchsorted(map_stamps, stamps, side="right") - 1
    else:
        which = np.zeros(stamps.shape[0], dtype=np.int64)
    keep = which >= 0
    if not keep.all():
        _log.warning(
            "%s: %d poses before the first map message dropped",
            recording.source,
            int((~keep).sum()),
        )
    stamps, poses, which = stamps[keep], poses[keep], which[keep]
    if stamps.size == 0:
        raise BagError(
            f"{recording.source}: no pose on {recording.pose_topic} arrives after the first map"
        )
    observers: dict[bytes, Callable[[float, float, float], StepObservation]] = {}
    rows: list[StepObservation] = []
    for (x, y, yaw), k in zip(poses, which, strict=True):
        g = maps[int(k)].grid
        key = g.geometry_key()
        if key not in observers:
            observers[key] = factory(g, goals)
        rows.append(observers[key](float(x), float(y), float(yaw)))
    terms = [r.term_deg for r in rows]
    observations = Observations(
        angle_deg=np.stack([r.angle_deg for r in rows]),
        path_m=np.stack([r.path_m for r in rows]),
        euclid_m=np.stack([r.euclid_m for r in rows]),
        term_deg=None
        if any(t is None for t in terms)
        else np.stack([t for t in terms if t is not None]),
    )
    clicks: list[Click] = []
    for c in recording.clicks:
        step = int(np.searchsorted(stamps, c.stamp_ns, side="left"))
        if step >= stamps.size:
            _log.warning(
                "%s: click at %d ns comes after the last step; ignored", c.topic, c.stamp_ns
            )
            continue
        goal = _nearest_goal(goals, c.x_m, c.y_m, click_radius_m)
        if goal is None:
            _log.warning(
                "%s: click at (%.2f, %.2f) is more than %.1f m from every goal; ignored",
                c.topic,
                c.x_m,
                c.y_m,
                click_radius_m,
            )
            continue
        clicks.append(Click(step=step, goal=goal))
    clicks.sort(key=lambda c: c.step)
    sequence, changes = _truth(truth, goals, clicks, poses[-1], recording.source)
    built = Trial(
        scenario=scenario,
        trial=trial,
        goal_names=tuple(g.name for g in goals),
        time_s=(stamps - stamps[0]).astype(np.float64) / _NS_PER_S,
        observations=observations,
        truth_sequence=sequence,
        change_steps=changes,
        clicks=tuple(clicks),
        poses=poses,
        source=recording.source,
    )
    return BagTrial(trial=built, stamps_ns=stamps, grid=maps[int(which[-1])].grid)


# ---- writing -------------------------------------------------------------------------------


@dataclass(frozen=True)
class RecordedBeliefs:
    """Beliefs read back from a bag written by :func:`write_belief_bag`."""

    stamps_ns: IntArray
    goal_names: tuple[str, ...]
    probabilities: FloatArray
    most_probable: tuple[str, ...] = field(default=())


def _replace_target(staged: Path, target: Path, force: bool) -> None:
    if target.exists() or target.is_symlink():
        if not force:
            raise OutputError(f"{target}: exists; pass --force to replace it")
        if target.is_dir():
            if not (target / "metadata.yaml").is_file():
                raise OutputError(f"{target}: is a folder but not a ROS 2 bag; not replacing it")
            shutil.rmtree(target)
        else:
            target.unlink()
    staged.replace(target)


_TOPIC = re.compile(r"^/?[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")


def check_topic_names(**topics: str) -> None:
    """Check output topic names: valid ROS names, all different (ParameterError otherwise).

    Examples
    --------
    >>> check_topic_names(belief_topic="/boir/belief", goal_topic="/boir/most_probable_goal")
    >>> check_topic_names(belief_topic="bad topic!")
    Traceback (most recent call last):
    ...
    boir.errors.ParameterError: belief_topic: 'bad topic!' is not a ROS topic name ...
    """
    for option, name in topics.items():
        if not isinstance(name, str) or not _TOPIC.match(name):
            raise ParameterError(
                f"{option}: {name!r} is not a ROS topic name (letters, digits and underscores "
                "in '/'-separated parts, each starting with a letter)"
            )
    names = list(topics.values())
    if len(set(names)) != len(names):
        raise ParameterError(f"output topics must differ, got {topics}")


def check_belief_bag_target(source: str | Path, target: str | Path) -> tuple[int, str]:
    """Check that ``target`` is named as the bag :func:`write_belief_bag` writes from ``source``.

    The copy has the input's format, so ``target`` must be a ``*.bag`` file for a ROS 1 input,
    and, for a ROS 2 input, a folder whose name does not end in ``.bag``, ``.mcap`` or ``.db3``
    (those name files; a ROS 2 bag is a folder holding ``metadata.yaml`` and the storage file).
    boir does not convert between ROS 1 and ROS 2, or between sqlite3 and MCAP.

    Returns
    -------
    (int, str)
        The ROS version and storage of ``source`` (as :class:`BagRecording` names them).

    Raises
    ------
    ParameterError
        ``target``'s name asks for another format, naming the path and what is expected, or
        ``target`` is ``source``.
    BagError
        ``source`` is not a bag.
    """
    src, dst = Path(source), Path(target)
    if dst.resolve() == src.resolve():
        raise ParameterError(
            f"{dst}: is the input bag itself; write the copy with the beliefs elsewhere"
        )
    version, storage = _storage_of(src)
    if version == 1:
        if dst.suffix != ".bag":
            raise ParameterError(
                f"{dst}: the input {src} is a ROS 1 bag, so the copy is a ROS 1 bag "
                f"file, which must be named *.bag (e.g. {dst.stem or dst.name}.bag); boir "
                "does not convert ROS 1 bags to ROS 2"
            )
    elif dst.suffix.lower() in _FILE_SUFFIXES:
        raise ParameterError(
            f"{dst}: names {_FILE_SUFFIXES[dst.suffix.lower()]}, but the input {src} "
            f"is a ROS 2 bag ({storage} storage), so the copy is a ROS 2 bag folder with "
            f"{storage} storage; give a folder name without {dst.suffix} (e.g. {dst.stem}); "
            "boir does not convert between bag formats"
        )
    return version, storage


def write_belief_bag(
    source: str | Path,
    target: str | Path,
    *,
    stamps_ns: npt.ArrayLike,
    goal_names: Sequence[str],
    probabilities: npt.ArrayLike,
    belief_topic: str = "/boir/belief",
    goal_topic: str = "/boir/most_probable_goal",
    force: bool = False,
) -> Path:
    """Copy a bag and add the belief and the most probable goal at each step.

    The copy has the input's format (ROS 1 bag, or ROS 2 bag with the same storage), and
    ``target`` must be named for it (:func:`check_belief_bag_target`). The belief
    is a ``std_msgs/msg/Float32MultiArray`` with one layout dimension of size N labelled with the
    goal names joined by commas (``"a,b,c"``); the most probable goal is a
    ``std_msgs/msg/String``. Both are written at the record time of each step, so RViz, rqt_plot
    (``/boir/belief/data[0]``) and Foxglove show them beside the input topics.

    The bag is written beside ``target`` and moved there only when complete; an existing
    ``target`` is refused unless ``force``.

    Raises
    ------
    ParameterError
        ``target``'s name asks for another format than the input's (a ROS 1 copy not named
        ``*.bag``; a ROS 2 copy named ``*.bag``, ``*.mcap`` or ``*.db3``).
    OutputError
        ``target`` exists (without ``force``) or cannot be written.
    BagError
        The input cannot be read, or the topics to add already exist in it.
    """
    require_rosbags()
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    src, dst = Path(source), Path(target)
    version, storage = check_belief_bag_target(src, dst)
    if (dst.exists() or dst.is_symlink()) and not force:
        raise OutputError(f"{dst}: exists; pass --force to replace it")
    names = tuple(goal_names)
    if any("," in n for n in names):
        raise BagError(
            f"goal names {names}: a name contains ',', which the belief layout label "
            "uses as separator"
        )
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    probs = np.asarray(probabilities, dtype=np.float64)
    if probs.shape != (stamps.shape[0], len(names)):
        raise ParameterError(
            f"probabilities: shape {probs.shape}, expected ({stamps.shape[0]}, {len(names)})"
        )
    store = get_typestore(Stores.ROS1_NOETIC if version == 1 else Stores.ROS2_HUMBLE)
    array_t = store.types["std_msgs/msg/Float32MultiArray"]
    layout_t = store.types["std_msgs/msg/MultiArrayLayout"]
    dim_t = store.types["std_msgs/msg/MultiArrayDimension"]
    string_t = store.types["std_msgs/msg/String"]
    label = ",".join(names)

    def serialize(msg: object, msgtype: str) -> bytes:
        if version == 1:
            return bytes(store.serialize_ros1(msg, msgtype))
        return bytes(store.serialize_cdr(msg, msgtype))

    try:
        parent = dst.resolve().parent
        parent.mkdir(parents=True, exist_ok=True)
        staging_dir = Path(tempfile.mkdtemp(prefix=f".{dst.name}.", dir=parent))
    except OSError as err:
        raise OutputError(f"{dst}: cannot create the output ({err})") from err
    staged = staging_dir / (dst.name or "out")
    try:
        with _open_reader(src) as reader:
            if {belief_topic, goal_topic} & {c.topic for c in reader.connections}:
                raise BagError(
                    f"{src}: already has a topic {belief_topic} or {goal_topic}; "
                    "choose other output topics"
                )
            writer: Any
            if version == 1:
                writer = Writer1(staged)
            else:
                plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
                writer = Writer2(staged, version=9, storage_plugin=plugin)
            with writer:
                conns = {}
                for c in reader.connections:
                    if version == 1:
                        conns[c.id] = writer.add_connection(
                            c.topic,
                            c.msgtype,
                            msgdef=c.msgdef.data,
                            md5sum=c.digest,
                            callerid=c.ext.callerid,
                            latching=c.ext.latching,
                        )
                    else:
                        have_def = bool(c.msgdef.data) and bool(c.digest)
                        conns[c.id] = writer.add_connection(
                            c.topic,
                            c.msgtype,
                            msgdef=c.msgdef.data if have_def else None,
                            rihs01=c.digest if have_def else None,
                            typestore=None if have_def else store,
                            serialization_format=c.ext.serialization_format,
                            offered_qos_profiles=c.ext.offered_qos_profiles,
                        )
                belief_conn = writer.add_connection(
                    belief_topic, "std_msgs/msg/Float32MultiArray", typestore=store
                )
                goal_conn = writer.add_connection(
                    goal_topic, "std_msgs/msg/String", typestore=store
                )
                pending = iter(range(stamps.shape[0]))
                nxt = next(pending, None)

                def flush(until_ns: int | None) -> int | None:
                    k = nxt
                    while k is not None and (until_ns is None or stamps[k] <= until_ns):
                        layout = layout_t(
                            dim=[dim_t(label=label, size=len(names), stride=len(names))],
                            data_offset=0,
                        )
                        msg = array_t(layout=layout, data=probs[k].astype(np.float32))
                        t = int(stamps[k])
                        writer.write(
                            belief_conn, t, serialize(msg, "std_msgs/msg/Float32MultiArray")
                        )
                        best = names[int(np.argmax(probs[k]))]
                        writer.write(
                            goal_conn, t, serialize(string_t(data=best), "std_msgs/msg/String")
                        )
                        k = next(pending, None)
                    return k

                for conn, stamp_ns, raw in reader.messages():
                    # Beliefs go right after the input message they answer, keeping time order.
                    writer.write(conns[conn.id], stamp_ns, raw)
                    nxt = flush(stamp_ns)
                nxt = flush(None)
        _replace_target(staged, dst, force)
    except OSError as err:
        raise OutputError(f"{dst}: cannot write the bag ({err})") from err
    finally:
        shutil.rmtree(staging_dir, ignore_errors=True)
    return dst


def read_beliefs(
    path: str | Path,
    *,
    belief_topic: str = "/boir/belief",
    goal_topic: str = "/boir/most_probable_goal",
) -> RecordedBeliefs:
    """Read the beliefs a bag holds (as :func:`write_belief_bag` or a boir node wrote them).

    Raises
    ------
    BagError
        The bag has no ``belief_topic`` or its messages do not carry goal names.
    """
    bag = Path(path)
    with _open_reader(bag) as reader:
        conns = [c for c in reader.connections if c.topic == belief_topic]
        if not conns:
            raise BagError(f"{bag}: no topic {belief_topic}")
        _check_type(belief_topic, conns[0].msgtype, ("std_msgs/msg/Float32MultiArray",), "a belief")
        goal_conns = [c for c in reader.connections if c.topic == goal_topic]
        stamps: list[int] = []
        rows: list[FloatArray] = []
        best: list[str] = []
        names: tuple[str, ...] = ()
        for conn, stamp_ns, raw in reader.messages(connections=conns + goal_conns):
            msg: Any = reader.deserialize(raw, conn.msgtype)
            if conn.topic == goal_topic:
                best.append(str(msg.data))
                continue
            if not msg.layout.dim:
                raise BagError(
                    f"topic {belief_topic}: a message has no layout dimension with the goal names"
                )
            names = tuple(str(msg.layout.dim[0].label).split(","))
            stamps.append(int(stamp_ns))
            rows.append(np.asarray(msg.data, dtype=np.float64))
    return RecordedBeliefs(
        stamps_ns=np.asarray(stamps, dtype=np.int64),
        goal_names=names,
        probabilities=np.asarray(rows, dtype=np.float64).reshape(len(rows), len(names)),
        most_probable=tuple(best),
    )
