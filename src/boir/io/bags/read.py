"""Reading ROS 1 and ROS 2 bags with rosbags: poses, maps and clicks as a :class:`BagRecording`.

rosbags is imported inside the functions, so importing this module does not import it.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

import numpy as np

from boir.errors import SHORT_REPR_LIMIT, BagError, BoirError, MissingExtraError, short_repr
from boir.io.bags.records import BagClick, BagGoalSet, BagMap, BagRecording, FixedTransform
from boir.io.goals import parse_goals
from boir.io.yamlfile import load_yaml_file
from boir.ros.messages import (
    CLICK_TYPES,
    DEFAULT_CLICK_TOPICS,
    MAP_TYPE,
    POSE_TYPES,
    grid_from_msg,
    norm_frame,
    point_of,
    pose_of,
)
from boir.trial import MAX_COORDINATE_M

__all__ = ["DEFAULT_GOALS_TOPIC", "STRING_TYPE", "read_bag", "require_rosbags"]

#: The live node's ``~goals`` topic for a node named ``/boir`` (``boir-ros1``, ``boir-ros2``).
DEFAULT_GOALS_TOPIC = "/boir/goals"
#: The goals topic's message type.
STRING_TYPE = "std_msgs/msg/String"

_log = logging.getLogger(__name__)


def require_rosbags() -> None:
    """Raise :class:`MissingExtraError` unless rosbags can be imported."""
    try:
        import rosbags  # noqa: F401
    except ImportError as err:
        raise MissingExtraError(
            "reading and writing ROS bags needs rosbags; install it with pip install 'boir[bag]'"
        ) from err


def _storage_of(path: Path) -> tuple[int, str]:
    if path.is_file() and path.suffix == ".bag":
        return 1, "rosbag1"
    meta = path / "metadata.yaml"
    if path.is_dir() and meta.is_file():
        doc = load_yaml_file(meta, error=BagError, what="ROS 2 bag metadata")
        try:
            storage = str(doc["rosbag2_bagfile_information"]["storage_identifier"])
        except (KeyError, TypeError) as err:
            raise BagError(
                f"{path}: cannot read metadata.yaml (no rosbag2_bagfile_information."
                f"storage_identifier: {type(err).__name__}: {err})"
            ) from err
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
    except BoirError:
        raise
    except (AnyReaderError, Exception) as err:
        # rosbags raises many kinds of error on a damaged bag (its ReaderError, but also
        # AssertionError, struct.error, KeyError, MemoryError for a corrupt size field, ...);
        # all mean the same here.
        raise BagError(f"{path}: cannot open the bag ({_reason(err)})") from err
    try:
        yield reader
    finally:
        with suppress(Exception):  # a damaged bag may fail to close, too; nothing to keep
            reader.close()


def _reason(err: BaseException) -> str:
    """``Type: message`` of a foreign error, the message cut short."""
    if isinstance(err, MemoryError):
        return "MemoryError: a damaged size field asks for more memory than there is"
    text = str(err).replace("\n", " ")
    if len(text) > 2 * SHORT_REPR_LIMIT:
        text = text[: 2 * SHORT_REPR_LIMIT - 3] + "..."
    return f"{type(err).__name__}: {text}" if text else type(err).__name__


def _messages(bag: Path, reader: Any, wanted: Sequence[Any]) -> Iterator[tuple[Any, int, Any]]:
    """``reader.messages(connections=wanted)``, every foreign error a BagError naming ``bag``.

    Iterating reads chunks lazily, so a bag damaged past its index fails here, not on open.
    """
    iterator = iter(reader.messages(connections=wanted))
    while True:
        try:
            item = next(iterator)
        except StopIteration:
            return
        except BoirError:
            raise
        except Exception as err:  # ReaderError, AssertionError, MemoryError, struct.error, ...
            raise BagError(
                f"{bag}: the bag is damaged; cannot read its messages ({_reason(err)})"
            ) from err
        stamp = item[1]
        if isinstance(stamp, bool) or not isinstance(stamp, int) or not 0 <= stamp < 2**63:
            # a damaged sqlite3 row gives None, a damaged record anything at all
            raise BagError(
                f"{bag}: the bag is damaged; a message on {item[0].topic} has the time stamp "
                f"{short_repr(stamp)} (expected nanoseconds 0..2**63-1)"
            )
        yield item


class _FrameCheck:
    """Maps frame ids to the map frame, or raises naming the topic."""

    def __init__(self, map_frame: str, transforms: Sequence[FixedTransform]) -> None:
        self.map_frame = norm_frame(map_frame)
        self.transforms = {t.frame_id: t for t in transforms}
        self._warned: set[str] = set()

    def transform(self, topic: str, frame_id: str) -> FixedTransform | None:
        frame = norm_frame(frame_id)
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


def _decoded(bag: Path, reader: Any, wanted: Sequence[Any]) -> Iterator[tuple[Any, int, Any]]:
    """:func:`_messages` deserialised: ``(connection, stamp_ns, message)``; BagError naming the
    topic, type and time of a message that does not decode."""
    for conn, stamp_ns, raw in _messages(bag, reader, wanted):
        try:
            msg = reader.deserialize(raw, conn.msgtype)
        except Exception as err:  # rosbags raises several types on corrupt data
            raise BagError(
                f"topic {conn.topic}: cannot decode a {conn.msgtype} message "
                f"at {stamp_ns} ns ({_reason(err)})"
            ) from err
        yield conn, stamp_ns, msg


def _usable(x: float, y: float, yaw: float) -> bool:
    """Finite, and within :data:`~boir.trial.MAX_COORDINATE_M` (a pose near 1.7e308 would
    overflow the geometry)."""
    return (
        math.isfinite(x)
        and math.isfinite(y)
        and math.isfinite(yaw)
        and abs(x) <= MAX_COORDINATE_M
        and abs(y) <= MAX_COORDINATE_M
        and abs(yaw) <= 1e6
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
    goals_topic: str | None = DEFAULT_GOALS_TOPIC,
) -> BagRecording:
    """Read poses, maps, clicks and goal sets from a ROS 1 or ROS 2 bag.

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
    goals_topic : str or None
        Topic of ``std_msgs/msg/String`` goal sets (the live node's ``~goals``, ``/boir/goals``
        for the node ``/boir``), each a goal-file YAML document; None, or a topic absent from
        the bag, reads none. A document that is not a usable goal set (not a goal file, fewer
        than two goals, another frame) is dropped with a warning, as the node drops it.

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
            elif c.topic == goals_topic:
                _check_type(c.topic, c.msgtype, (STRING_TYPE,), "a goal set")
        if map_topic is not None and map_topic not in topics:
            raise BagError(
                f"{bag}: the map topic {map_topic} never arrives (the bag has "
                f"{listing}); record it, or give a map file with --map"
            )
        wanted = [
            c
            for c in reader.connections
            if c.topic in (pose_topic, map_topic, goals_topic) or c.topic in click_topics
        ]
        stamps: list[int] = []
        poses: list[tuple[float, float, float]] = []
        maps: list[BagMap] = []
        clicks: list[BagClick] = []
        goal_sets: list[BagGoalSet] = []
        bad_poses = 0
        for conn, stamp_ns, msg in _decoded(bag, reader, wanted):
            if conn.topic == pose_topic:
                frame, x, y, yaw = pose_of(msg, conn.msgtype)
                if not _usable(x, y, yaw):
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
                grid = grid_from_msg(msg, source=f"{bag}:{conn.topic}@{stamp_ns}")
                maps.append(BagMap(int(stamp_ns), grid))
            elif conn.topic == goals_topic:
                found = _goal_set(str(msg.data), conn.topic, int(stamp_ns), frames.map_frame)
                if found is not None:
                    goal_sets.append(found)
            else:
                frame, x, y = point_of(msg, conn.msgtype)
                if not _usable(x, y, 0.0):
                    _log.warning(
                        "%s: click at %d ns has a non-finite or far-off point; ignored",
                        conn.topic,
                        stamp_ns,
                    )
                    continue
                tf = frames.transform(conn.topic, frame)
                if tf is not None:
                    x, y, _ = tf.apply(x, y, 0.0)
                clicks.append(BagClick(int(stamp_ns), x, y, conn.topic))
    if not poses:
        dropped = (
            f" ({bad_poses} dropped: non-finite or beyond {MAX_COORDINATE_M:g} m)"
            if bad_poses
            else ""
        )
        raise BagError(f"{bag}: topic {pose_topic} holds no usable pose messages{dropped}")
    if bad_poses:
        _log.warning(
            "%s: dropped %d pose messages with non-finite or far-off values (beyond %g m)",
            pose_topic,
            bad_poses,
            MAX_COORDINATE_M,
        )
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
        goal_sets=tuple(goal_sets),
    )


def _goal_set(text: str, topic: str, stamp_ns: int, map_frame: str) -> BagGoalSet | None:
    """A goals-topic message as a goal set, or None (logged) where the live node drops it
    (:meth:`boir.ros.node.NodeCore.on_goals`)."""
    source = f"{topic}@{stamp_ns}"
    try:
        goal_set = parse_goals(text, source=source)
    except BoirError as err:
        _log.warning("goal set dropped: %s", " ".join(str(err).split()))
        return None
    if norm_frame(goal_set.frame_id) not in (map_frame, ""):
        _log.warning(
            "%s: goal set in frame %r, not the map frame %r: dropped",
            source,
            goal_set.frame_id,
            map_frame,
        )
        return None
    return BagGoalSet(stamp_ns, tuple(goal_set.goals), topic)
