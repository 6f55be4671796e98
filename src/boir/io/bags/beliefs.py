"""Beliefs into bags and back: a copy of a bag with boir's belief topics added.

rosbags is imported inside the functions, so importing this module does not import it.
"""

from __future__ import annotations

import re
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from boir.errors import BagError, GoalError, OutputError, ParameterError
from boir.io.bags.read import (
    _check_type,
    _decoded,
    _messages,
    _open_reader,
    _storage_of,
    require_rosbags,
)
from boir.io.bags.records import RecordedBeliefs
from boir.io.outdir import remove_stale_staging, staging_prefix
from boir.ros.messages import belief_label, goal_names_from_label
from boir.trial import FloatArray

__all__ = ["check_belief_bag_target", "check_topic_names", "read_beliefs", "write_belief_bag"]

# File suffixes that name a bag file (ROS 1) or a ROS 2 storage file, never a ROS 2 bag folder.
_FILE_SUFFIXES = {".bag": "a ROS 1 bag file", ".mcap": "an MCAP file", ".db3": "a sqlite3 file"}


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
    present: npt.ArrayLike | None = None,
) -> Path:
    """Copy a bag and add the belief and the most probable goal at each step.

    The copy has the input's format (ROS 1 bag, or ROS 2 bag with the same storage), and
    ``target`` must be named for it (:func:`check_belief_bag_target`). The belief
    is a ``std_msgs/msg/Float32MultiArray`` with one layout dimension of size N labelled with the
    goal names joined by ``|`` (``"a|b|c"``, :func:`boir.ros.messages.belief_label`: no commas,
    so ``rostopic echo -p`` keeps one CSV column for it); the most probable goal is a
    ``std_msgs/msg/String``. Both are written at the record time of each step, so RViz, rqt_plot
    (``/boir/belief/data[0]``) and Foxglove show them beside the input topics.

    The bag is written beside ``target`` and moved there only when complete; an existing
    ``target`` is refused unless ``force``.

    ``present`` (bool, the shape of ``probabilities``), when the goal set changed during the
    bag (a trial's ``observations.present``): each belief then names and holds only the goals
    present at its step, as the live node publishes it.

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
    try:
        belief_label(names)
    except GoalError as err:
        raise BagError(str(err)) from err
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    probs = np.asarray(probabilities, dtype=np.float64)
    if probs.shape != (stamps.shape[0], len(names)):
        raise ParameterError(
            f"probabilities: shape {probs.shape}, expected ({stamps.shape[0]}, {len(names)})"
        )
    mask = np.ones(probs.shape, dtype=bool) if present is None else np.asarray(present, bool)
    if mask.shape != probs.shape or not mask.any(axis=1).all():
        raise ParameterError(
            f"present: shape {mask.shape}, expected {probs.shape} with a goal at every step"
        )
    labels = {
        row.tobytes(): belief_label(tuple(n for n, here in zip(names, row, strict=True) if here))
        for row in mask
    }
    store = get_typestore(Stores.ROS1_NOETIC if version == 1 else Stores.ROS2_HUMBLE)
    array_t = store.types["std_msgs/msg/Float32MultiArray"]
    layout_t = store.types["std_msgs/msg/MultiArrayLayout"]
    dim_t = store.types["std_msgs/msg/MultiArrayDimension"]
    string_t = store.types["std_msgs/msg/String"]

    def serialize(msg: object, msgtype: str) -> bytes:
        if version == 1:
            return bytes(store.serialize_ros1(msg, msgtype))
        return bytes(store.serialize_cdr(msg, msgtype))

    try:
        parent = dst.resolve().parent
        parent.mkdir(parents=True, exist_ok=True)
        remove_stale_staging(dst)  # what a killed run left beside the output
        staging_dir = Path(tempfile.mkdtemp(prefix=staging_prefix(dst), dir=parent))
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
                        row, n = mask[k], int(mask[k].sum())
                        layout = layout_t(
                            dim=[dim_t(label=labels[row.tobytes()], size=n, stride=n)],
                            data_offset=0,
                        )
                        msg = array_t(layout=layout, data=probs[k][row].astype(np.float32))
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

                for conn, stamp_ns, raw in _messages(src, reader, ()):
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
        per_step: list[tuple[str, ...]] = []
        for conn, stamp_ns, msg in _decoded(bag, reader, conns + goal_conns):
            if conn.topic == goal_topic:
                best.append(str(msg.data))
                continue
            if not msg.layout.dim:
                raise BagError(
                    f"topic {belief_topic}: a message has no layout dimension with the goal names"
                )
            # "a|b|c", or "a,b,c" in bags boir 0.1 wrote
            dim = msg.layout.dim[0]
            names = goal_names_from_label(str(dim.label), int(dim.size) or None)
            row = np.asarray(msg.data, dtype=np.float64)
            if row.shape != (len(names),):
                raise BagError(
                    f"topic {belief_topic}: a message at {stamp_ns} ns holds {row.size} "
                    f"values for the {len(names)} goals its label names"
                )
            stamps.append(int(stamp_ns))
            rows.append(row)
            per_step.append(names)
    if len(set(per_step)) <= 1:
        return RecordedBeliefs(
            stamps_ns=np.asarray(stamps, dtype=np.int64),
            goal_names=names,
            probabilities=np.asarray(rows, dtype=np.float64).reshape(len(rows), len(names)),
            most_probable=tuple(best),
        )
    # The goal set changed: one column per goal, in order of first appearance, 0 where absent.
    every = tuple(dict.fromkeys(n for step in per_step for n in step))
    column = {n: j for j, n in enumerate(every)}
    table = np.zeros((len(rows), len(every)), dtype=np.float64)
    for k, (step, row) in enumerate(zip(per_step, rows, strict=True)):
        table[k, [column[n] for n in step]] = row
    return RecordedBeliefs(
        stamps_ns=np.asarray(stamps, dtype=np.int64),
        goal_names=every,
        probabilities=table,
        most_probable=tuple(best),
        names_per_step=tuple(per_step),
    )
