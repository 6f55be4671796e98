"""The logic of boir's ROS nodes, with no ROS in it: plain data in, plain data out.

Both nodes (:mod:`boir.ros.ros1`, :mod:`boir.ros.ros2`) turn their messages into the small
records below, call :class:`NodeCore` and turn what it returns back into messages. Everything a
node decides is decided here, so it is tested here, without a ROS installation:

* **Maps** (:class:`MapIn`, an ``OccupancyGrid`` as a flat array plus metadata) are handed to a
  worker thread that computes the path-length fields of every goal; a callback never waits for
  that. When the fields are ready they replace the old ones under a lock, so an update uses
  either the old map's fields or the new map's, never a mix. A map that cannot be used (wrong
  frame, a goal in an obstacle, malformed data) is logged and the old one stays.
  With the default observer the fields are solved in a child process, which :meth:`NodeCore.close`
  stops at once, so a node can exit promptly at any moment.
* **Poses** (:class:`PoseIn`) arriving before the first map is ready get no belief (one log
  line). Otherwise each pose (or, with ``rate_hz``, each :meth:`NodeCore.tick`) advances the
  filter and returns a :class:`BeliefOut`: the belief with the goal names, the most probable
  goal, and marker descriptions (:class:`MarkerOut`) sized and coloured by probability.
* **Clicks** (:class:`ClickIn`, a map point) select the nearest goal within ``click_radius_m``
  and take effect at the next update, whatever their stamp.
* **Time**: messages are taken in the order they arrive; header stamps only measure durations
  (AIRM's window). A stamp a little older than the last one (AMCL stamps poses with the laser
  scan's time, RViz stamps clicks with "now") is taken as the last time. A jump back of more
  than ``time_jump_tolerance_s`` (1 s), or ``/clock`` going back (:meth:`NodeCore.on_clock`),
  is a genuine reset (a bag loop, a simulation restart): the belief is reset once, logged.
* **Goal sets** (:meth:`NodeCore.on_goals`, a goal-file YAML document as the ``~goals`` topic
  carries it) replace the goals at run time, by name: goals that stay keep their belief, new ones
  enter with 1/N, missing ones leave (their mass renormalised over the rest). The new goals'
  fields are solved on the worker thread; until they are ready the node keeps updating over the
  old goal set.
* **Frames**: poses and clicks in another frame are transformed into the map frame with a
  :data:`TransformLookup` (tf in the nodes) when one is given and knows the transform; else they
  are dropped with a warning.
* Malformed or wrong-frame messages are logged and dropped; no callback raises.

Examples
--------
>>> import numpy as np
>>> from boir.trial import Goal, StepObservation
>>> def straight(grid, goals):
...     def observe(x, y, yaw):
...         d = np.array([np.hypot(g.x - x, g.y - y) for g in goals])
...         b = np.degrees([np.arctan2(g.y - y, g.x - x) - yaw for g in goals])
...         a = np.abs((b + 180.0) % 360.0 - 180.0)
...         return StepObservation(angle_deg=a, path_m=d, euclid_m=d)
...     return observe
>>> config = NodeConfig(goals=(Goal("a", 4.5, 0.5), Goal("b", 0.5, 4.5)), method="BOIR")
>>> core = NodeCore(config, observer_factory=straight, synchronous=True)
>>> core.on_map(MapIn(data=[0] * 25, width=5, height=5, resolution_m=1.0))
>>> out = core.on_pose(PoseIn(t_s=0.0, x_m=0.5, y_m=0.5, yaw_rad=0.0))
>>> out.most_probable
'a'
>>> core.close()
"""

from __future__ import annotations

import contextlib
import logging
import math
import pickle
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property, partial
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from boir.errors import BoirError, GoalError, MapError, ParameterError
from boir.evaluation import MethodConfig
from boir.fields import METRICS
from boir.grid import OccupancyGrid, costmap_named
from boir.io.goals import goals_from
from boir.io.yamlfile import load_yaml_file
from boir.methods import get_method, method_names
from boir.params import DEFAULT_AIRM_WINDOW_S, MethodParams
from boir.ros.limits import MAX_RATE_HZ, check_click_radius
from boir.ros.messages import (
    POSE_TYPE_NAMES,
    belief_label,
    check_goal_names,
    norm_frame,
    transform_pose_2d,
)
from boir.stream import Observe, StreamingRecognizer
from boir.trial import Goal

__all__ = [
    "METHOD_PARAMETERS",
    "POSE_TYPES",
    "ROS2_OWN_PARAMETERS",
    "BeliefOut",
    "ClickIn",
    "FunctionLog",
    "LogSink",
    "MapIn",
    "MarkerOut",
    "NodeConfig",
    "NodeCore",
    "ObserverFactory",
    "PoseIn",
    "PythonLog",
    "TransformLookup",
    "UnknownParameterError",
    "describe_parameter_sources",
    "read_ros2_params_file",
    "ros2_topic_name",
    "topic_enabled",
    "transform_pose_2d",
]

#: Pose message types a node can subscribe to (short names, as the ``pose_type`` parameter).
POSE_TYPES: tuple[str, ...] = tuple(POSE_TYPE_NAMES)

#: ``(grid, goals) -> observe``: builds the pose observer of a map (runs on the worker thread).
ObserverFactory = Callable[[OccupancyGrid, Sequence[Goal]], Observe]

#: ``(target_frame, source_frame, t_s) -> (x_m, y_m, yaw_rad)`` of the source frame's origin in
#: the target frame, or None when the transform is not known (tf's ``lookup_transform``).
TransformLookup = Callable[[str, str, float], "tuple[float, float, float] | None"]

#: Parameters rclpy declares on every node itself (Jazzy and Iron add
#: ``start_type_description_service``); ``qos_overrides.*`` are rclpy's too.
ROS2_OWN_PARAMETERS: frozenset[str] = frozenset({"use_sim_time", "start_type_description_service"})
_ROS2_OWN_PREFIXES = ("qos_overrides.",)

# Wrong-frame messages at 10-50 Hz would flood the log: say it once per frame, then every this
# many drops.
_DROP_LOG_EVERY = 100

# The topic value that disables an optional topic (an empty value cannot be given as a ROS 1
# command-line parameter).
_DISABLED = "none"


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


# ---- configuration -------------------------------------------------------------------------


class UnknownParameterError(ParameterError):
    """Private parameters the node does not know (a misspelling, or left from an earlier run).

    ``names`` holds the unknown names, so a binding can say how to clear them.
    """

    def __init__(self, message: str, names: Sequence[str]) -> None:
        super().__init__(message)
        self.names = tuple(names)


def topic_enabled(topic: str) -> bool:
    """Whether a topic parameter names a topic: ``""`` and ``"none"`` disable it.

    Examples
    --------
    >>> [topic_enabled(t) for t in ("clicked_point", "none", " None ", "")]
    [True, False, False, False]
    """
    return topic.strip().lower() not in ("", _DISABLED)


def ros2_topic_name(topic: str) -> str:
    """A ROS 1 style private name (``~belief``) in ROS 2's spelling (``~/belief``).

    Examples
    --------
    >>> ros2_topic_name("~belief"), ros2_topic_name("~/belief"), ros2_topic_name("map")
    ('~/belief', '~/belief', 'map')
    """
    if topic.startswith("~") and not topic.startswith("~/"):
        return "~/" + topic[1:]
    return topic


def read_ros2_params_file(path: str | Path, node_name: str = "boir") -> dict[str, Any]:
    """The parameters of one node in a ROS 2 ``--params-file`` YAML (``ros__parameters``).

    Accepts the node's name with or without a leading ``/``, and the ``/**`` wildcard (whose
    values the node's own entry overrides, as rclpy does).

    Examples
    --------
    >>> import tempfile
    >>> f = Path(tempfile.mkdtemp()) / "p.yaml"
    >>> _ = f.write_text("boir:\\n  ros__parameters:\\n    method: BOIR\\n")
    >>> read_ros2_params_file(f)
    {'method': 'BOIR'}
    >>> import shutil; shutil.rmtree(f.parent)
    """
    where = Path(path)
    doc = load_yaml_file(where, error=ParameterError, what="the parameters file")
    if not isinstance(doc, Mapping):
        raise ParameterError(f"{where}: expected a mapping of node names to ros__parameters")
    out: dict[str, Any] = {}
    name = node_name.strip("/")
    found = False
    for key in ("/**", name, "/" + name):
        entry = doc.get(key)
        if entry is None:
            continue
        params = entry.get("ros__parameters") if isinstance(entry, Mapping) else None
        if not isinstance(params, Mapping):
            raise ParameterError(f"{where}: {key}: expected a ros__parameters mapping")
        out.update(params)
        found = True
    if not found:
        raise ParameterError(
            f"{where}: no parameters for node {name!r} (expected a top-level key {name!r} "
            "or '/**' holding ros__parameters)"
        )
    return out


def describe_parameter_sources(
    config: NodeConfig,
    *,
    command_line: Collection[str],
    server: Collection[str] = (),
    command_line_label: str = "the command line",
    server_label: str | None = "the parameter server",
) -> str:
    """One log line saying where every parameter came from (command line, server, defaults).

    ``server_label=None`` leaves the server out (ROS 2: every value is an override given with
    ``--ros-args``).

    Examples
    --------
    >>> c = NodeConfig(goals=[{"name": "a", "x": 0, "y": 0}, {"name": "b", "x": 1, "y": 0}])
    >>> describe_parameter_sources(c, command_line=["goals"], server=[]).split(";")[0]
    'parameters from the command line: goals'
    """
    given = set(command_line) | set(server)
    defaults = [
        f"{n}={getattr(config, n)!r}" for n in NodeConfig.parameter_names() if n not in given
    ]
    parts = [f"from {command_line_label}: {', '.join(sorted(command_line)) or '(none)'}"]
    if server_label is not None:
        server_only = sorted(set(server) - set(command_line))
        parts.append(f"from {server_label}: {', '.join(server_only) or '(none)'}")
    parts.append(f"defaults: {', '.join(defaults) or '(none)'}")
    return "parameters " + "; ".join(parts)


@dataclass(frozen=True)
class NodeConfig:
    """Parameters of a boir node (the ROS parameters of the same names).

    Attributes
    ----------
    goals : tuple of Goal
        The goal set in the map frame. Also accepted: a goal YAML file
        (:func:`boir.io.goals.read_goals`), a list of ``{name, x, y}`` mappings, or that list as
        an inline YAML string (``"[{name: a, x: 1, y: 2}, ...]"``, for ROS 2 parameters).
    method : str
        Recogniser registry name (``"BOIR-AIRM"``).
    airm_window_s, activated_belief, threshold_belief : float
        AIRM's window (seconds), λ and tB.
    weight_angle, weight_path, path_max_m, switch_probability : float
        BOIR's parameters (:class:`boir.params.BOIRParams`); every method takes the
        parameters it has (:meth:`method_params`).
    rbii1_rate_per_m, ecf_heading_gain : float
        Baselines' parameters.
    click_radius_m : float
        A click selects the nearest goal within this distance (4 m; positive, finite).
    time_jump_tolerance_s : float
        A stamp at most this much older than the last one is taken as the last time (arrival
        order); a jump back of more than this resets the belief (1 s; positive, finite).
    map_frame : str
        Frame of goals and map; poses and clicks in other frames are transformed with tf when
        it knows the transform, else dropped.
    rate_hz : float
        0: update on every pose message; > 0: update on a timer at this rate with the latest
        pose (the authors ran 4 Hz), at most :data:`boir.ros.limits.MAX_RATE_HZ` (1000 Hz).
    costmap : {"ros", "erl"}
        Costmap settings of the path-length fields: ROS defaults or the paper's experiment.
    metric : str
        Path metric of the fields (``"cost"``, ``"geodesic"``, ``"euclidean"``).
    pose_topic, pose_type, map_topic, map_file, clicked_point_topic, nav_goal_topic : str
        Inputs, relative names (resolved in the node's namespace); ``none`` (or empty)
        disables a click topic; a non-empty ``map_file`` replaces the map topic.
    belief_topic, belief_stamped_topic, goal_topic, marker_topic : str
        Outputs, private names (``~belief`` is ``/boir/belief`` for a node ``/boir``); ``none``
        disables one.
    marker_lifetime_s : float
        How long RViz keeps a marker that is not refreshed (0: for ever).
    goals_topic : str
        Input (private name, ``~goals``; ``none`` disables it): a latched ``std_msgs/String``
        holding a goal-file YAML document that replaces the goal set at run time, by name
        (:meth:`NodeCore.on_goals`).
    params_file : str
        boir's parameter file (:mod:`boir.io.paramsfile`, the file of ``boir evaluate
        --params``; not a ROS parameters file), read at start-up; empty: none. ``method`` may
        then name one of its variants, and a method the file gives parameters runs with the
        file's, not with the single parameters above (which still apply to the methods the
        file does not name). The file's per-scenario entries do not apply: a node has no
        scenario.
    """

    goals: tuple[Goal, ...]
    method: str = "BOIR-AIRM"
    airm_window_s: float = DEFAULT_AIRM_WINDOW_S
    activated_belief: float = 0.95
    threshold_belief: float = 0.35
    weight_angle: float = 0.6
    weight_path: float = 0.4
    path_max_m: float = 25.0
    switch_probability: float = 0.2
    rbii1_rate_per_m: float = 5.5
    ecf_heading_gain: float = 10.0
    click_radius_m: float = 4.0
    time_jump_tolerance_s: float = 1.0
    map_frame: str = "map"
    rate_hz: float = 0.0
    costmap: str = "ros"
    metric: str = "cost"
    pose_topic: str = "amcl_pose"
    pose_type: str = "PoseWithCovarianceStamped"
    map_topic: str = "map"
    map_file: str = ""
    clicked_point_topic: str = "clicked_point"
    nav_goal_topic: str = "move_base_simple/goal"
    belief_topic: str = "~belief"
    belief_stamped_topic: str = "~belief_stamped"
    goal_topic: str = "~most_probable_goal"
    marker_topic: str = "~markers"
    marker_lifetime_s: float = 10.0
    goals_topic: str = "~goals"
    params_file: str = ""
    extra: Mapping[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "goals", goals_from(self.goals, "parameter goals"))
        if len(self.goals) < 2:
            raise GoalError(f"goals: expected at least 2 goals, got {len(self.goals)}")
        # ParameterError listing the registered methods and params_file's variants; the file
        # is read here, so a missing or bad one stops the node at start-up.
        self._file_methods.check_methods([self.method])
        if self.pose_type not in POSE_TYPES:
            raise ParameterError(
                f"pose_type {self.pose_type!r}: expected one of {', '.join(POSE_TYPES)}"
            )
        costmap_named(self.costmap)  # ParameterError naming the known costmaps
        if self.metric not in METRICS:
            raise ParameterError(f"metric {self.metric!r}: expected one of {', '.join(METRICS)}")
        if not topic_enabled(self.pose_topic):
            raise ParameterError(f"pose_topic {self.pose_topic!r}: the pose topic is required")
        if not self.map_file and not topic_enabled(self.map_topic):
            raise ParameterError(
                f"map_topic {self.map_topic!r}: a map topic is required unless map_file is given"
            )
        if not (math.isfinite(self.time_jump_tolerance_s) and self.time_jump_tolerance_s > 0):
            raise ParameterError(
                "time_jump_tolerance_s: expected a positive number of seconds, got "
                f"{self.time_jump_tolerance_s!r}"
            )
        if not (math.isfinite(self.marker_lifetime_s) and self.marker_lifetime_s >= 0):
            raise ParameterError(
                "marker_lifetime_s: expected a number of seconds >= 0 (0: for ever), got "
                f"{self.marker_lifetime_s!r}"
            )
        if not (math.isfinite(self.rate_hz) and self.rate_hz >= 0):
            raise ParameterError(f"rate_hz: expected a number >= 0, got {self.rate_hz!r}")
        if self.rate_hz > MAX_RATE_HZ:
            # A timer faster than any pose topic only repeats poses, and spins a CPU.
            raise ParameterError(
                f"rate_hz: expected 0 (every pose) or a rate of at most {MAX_RATE_HZ:g} Hz, "
                f"got {self.rate_hz!r}"
            )
        check_click_radius(self.click_radius_m)
        if not (math.isfinite(self.airm_window_s) and self.airm_window_s > 0):
            raise ParameterError(
                f"airm_window_s: expected a positive number of seconds, got {self.airm_window_s!r}"
            )
        check_goal_names([g.name for g in self.goals], "parameter goals")
        # Validate now, not at the first pose: the method's parameters, and every other
        # method's too, so that a bad value is refused even where this method ignores it.
        # (params_file's values were checked when it was read.)
        registered = method_names()
        for name in sorted(registered, key=lambda n: n != self.method):  # this method first
            self._node_method_params(name)
        self.method_params()

    @classmethod
    def parameter_names(cls) -> tuple[str, ...]:
        """The node's parameter names, in declaration order."""
        return tuple(f for f in cls.__dataclass_fields__ if f != "extra")

    @classmethod
    def from_params(
        cls,
        params: Mapping[str, Any],
        *,
        defaults: Mapping[str, Any] | None = None,
        unknown_hint: str = "",
    ) -> NodeConfig:
        """Build from a mapping of ROS parameters; unknown names are an UnknownParameterError.

        ``defaults`` overrides some of the built-in defaults (the ROS 2 node's topics);
        ``unknown_hint`` is appended to the message about unknown names (how to clear them).

        Examples
        --------
        >>> c = NodeConfig.from_params({"goals": [{"name": "a", "x": 1, "y": 2},
        ...                                       {"name": "b", "x": 3, "y": 4}],
        ...                             "method": "BOIR", "rate_hz": 4})
        >>> c.goals[1], c.rate_hz
        (Goal(name='b', x=3.0, y=4.0), 4.0)
        """
        if "goals" not in params:
            raise ParameterError(
                "parameter goals: required (a goal YAML file or a list of {name, x, y})"
            )
        known = set(cls.parameter_names())
        unknown = sorted(set(params) - known)
        if unknown:
            raise UnknownParameterError(
                f"unknown parameters {', '.join(unknown)}; known: {', '.join(sorted(known))}"
                + (f"; {unknown_hint}" if unknown_hint else ""),
                unknown,
            )
        kwargs: dict[str, Any] = {}
        for name, value in {**(defaults or {}), **params}.items():
            default = cls.__dataclass_fields__[name].default
            if name == "goals":
                kwargs[name] = value
            elif isinstance(default, float):
                if isinstance(value, bool):
                    raise ParameterError(f"parameter {name}: expected a number, got {value!r}")
                try:
                    kwargs[name] = float(value)
                except (TypeError, ValueError):
                    raise ParameterError(
                        f"parameter {name}: expected a number, got {value!r}"
                    ) from None
            else:
                kwargs[name] = str(value)
        return cls(**kwargs)

    @classmethod
    def from_ros2_params(cls, params: Mapping[str, Any], node_name: str = "boir") -> NodeConfig:
        """Build from a ROS 2 node's parameters: rclpy's own are skipped, ROS 2 defaults used.

        rclpy declares some parameters on every node itself (:data:`ROS2_OWN_PARAMETERS`,
        ``qos_overrides.*``); they are not boir's, so they are neither used nor refused. The
        nav-goal topic defaults to ``goal_pose`` (RViz2's *2D Goal Pose* tool).

        Examples
        --------
        >>> c = NodeConfig.from_ros2_params({
        ...     "goals": "[{name: a, x: 0, y: 0}, {name: b, x: 1, y: 0}]",
        ...     "use_sim_time": False, "start_type_description_service": True})
        >>> c.nav_goal_topic
        'goal_pose'
        """
        ours = {k: v for k, v in params.items() if not is_ros2_own_parameter(k)}
        return cls.from_params(
            ours,
            defaults=ROS2_DEFAULTS,
            unknown_hint=(
                f"remove them from the -p arguments or the --params-file of node {node_name!r}"
            ),
        )

    def runtime_change_rejection(self, name: str, value: object) -> str | None:
        """Why a parameter cannot be set while the node runs, or None if the change is fine.

        rclpy's own parameters may change; boir's parameters are read at start-up (the map's
        fields, the recogniser and the subscriptions are built from them), so a change is
        refused with the reason instead of being accepted and ignored.
        """
        if is_ros2_own_parameter(name):
            return None
        if name not in self.parameter_names():
            return f"{name}: not a parameter of boir"
        if getattr(self, name) == value:
            return None
        return f"{name}: read at start-up only; restart the node to change it"

    @property
    def enabled_click_topics(self) -> tuple[str, ...]:
        """The click topics to subscribe to (``none`` and empty ones left out)."""
        return tuple(t for t in (self.clicked_point_topic, self.nav_goal_topic) if topic_enabled(t))

    def method_params(self, method: str | None = None) -> MethodParams:
        """The parameter object of ``method`` (default: the node's) from the node's parameters.

        Built through the registry (:func:`boir.methods.get_method`): each node parameter goes
        to the field of the same meaning (:data:`METHOD_PARAMETERS`) if the method has one;
        ``params_file``'s parameters of a method, and its variants, take precedence
        (:meth:`method_config`).

        Examples
        --------
        >>> c = NodeConfig(goals=[{"name": "a", "x": 0, "y": 0}, {"name": "b", "x": 1, "y": 0}],
        ...                method="RBII-1", rbii1_rate_per_m=9.0)
        >>> c.method_params()
        RBII1Params(rate_per_m=9.0, switch_probability=0.2)
        """
        return self.method_config().params_for(self.method if method is None else method)

    def method_config(self) -> MethodConfig:
        """Every method's parameters in this node, with ``params_file``'s variants.

        The node's parameters give every registered method's (:data:`METHOD_PARAMETERS`);
        a method ``params_file`` names takes the file's instead
        (:meth:`boir.evaluation.MethodConfig.with_file`, as ``boir evaluate --params``).
        """
        return self._methods

    def describe_method(self) -> str:
        """The method for the start-up log: its name, and where its parameters come from.

        Examples
        --------
        >>> NodeConfig(goals=[{"name": "a", "x": 0, "y": 0}, {"name": "b", "x": 1, "y": 0}],
        ...            method="BOIR").describe_method()
        'BOIR'
        """
        file = self._file_methods
        if self.method in file.variants:
            base = file.variants[self.method].base
            return f"{self.method} (a variant of {base} from params_file {self.params_file})"
        if self.method in file.params:
            return f"{self.method} (parameters from params_file {self.params_file})"
        return self.method

    @cached_property
    def _file_methods(self) -> MethodConfig:
        """``params_file`` read once (an empty config without a file)."""
        if not self.params_file:
            return MethodConfig()
        from boir.io.paramsfile import read_params_file

        try:
            return read_params_file(self.params_file)
        except BoirError as err:  # the file's own message, naming the parameter too
            raise ParameterError(f"parameter params_file: {err}") from err

    @cached_property
    def _methods(self) -> MethodConfig:
        own = MethodConfig(params={name: self._node_method_params(name) for name in method_names()})
        return own.with_file(self._file_methods)

    def _node_method_params(self, method: str) -> MethodParams:
        """A registered method's parameter object from the node's single parameters."""
        spec = get_method(method)
        known = {p.name for p in spec.params_type.spec()}
        return spec.params(
            {
                field_name: getattr(self, node_name)
                for node_name, field_name in METHOD_PARAMETERS.items()
                if field_name in known
            }
        )

    def make_stream(
        self, observe: Observe, goals: Sequence[Goal] | None = None
    ) -> StreamingRecognizer:
        """The streaming recogniser these parameters describe (built through the registry),
        over ``goals`` if given."""
        return StreamingRecognizer(
            observe,
            self.goals if goals is None else goals,
            # A variant runs its base's model under its own name (boir.evaluation.Variant).
            method=self.method_config().recognizer(self.method),
            click_radius_m=self.click_radius_m,
            # The core orders time itself (NodeCore._clock), so the stream never sees a jump.
            on_time_jump="raise",
        )


#: Node parameter → the field of the same meaning in the methods' parameter objects
#: (:mod:`boir.params`); a method takes the ones it has.
METHOD_PARAMETERS: Mapping[str, str] = {
    "weight_angle": "weight_angle",
    "weight_path": "weight_path",
    "path_max_m": "path_max_m",
    "switch_probability": "switch_probability",
    "activated_belief": "activated_belief",
    "threshold_belief": "threshold_belief",
    "airm_window_s": "window_s",
    "rbii1_rate_per_m": "rate_per_m",
    "ecf_heading_gain": "heading_gain",
}

#: The ROS 2 node's defaults where they differ from ROS 1's.
ROS2_DEFAULTS: Mapping[str, Any] = {"nav_goal_topic": "goal_pose"}


def is_ros2_own_parameter(name: str) -> bool:
    """Whether rclpy declared the parameter itself (see :data:`ROS2_OWN_PARAMETERS`)."""
    return name in ROS2_OWN_PARAMETERS or name.startswith(_ROS2_OWN_PREFIXES)


def default_observer_factory(config: NodeConfig) -> ObserverFactory:
    """Path-length fields on the map with the configured costmap and metric."""
    from boir.observe import make_observer_factory

    return make_observer_factory(config.costmap, config.metric)


# ---- markers -------------------------------------------------------------------------------


def goal_markers(goals: Sequence[Goal], probabilities: Sequence[float]) -> tuple[MarkerOut, ...]:
    """A sphere per goal, 0.4 m to 1.6 m across by probability and grey→green, plus a label.

    Examples
    --------
    >>> m = goal_markers([Goal("a", 0.0, 0.0), Goal("b", 1.0, 0.0)], [0.75, 0.25])
    >>> [(x.kind, x.goal_name, round(x.scale_m, 2)) for x in m]
    [('sphere', 'a', 1.3), ('sphere', 'b', 0.7), ('text', 'a', 0.5), ('text', 'b', 0.5)]
    """
    spheres, labels = [], []
    n = len(goals)
    for k, (goal, p) in enumerate(zip(goals, probabilities, strict=True)):
        p = min(max(float(p), 0.0), 1.0)
        # From grey (0.6, 0.6, 0.6) at p = 0 to green (0.1, 0.9, 0.1) at p = 1.
        rb = 0.6 - 0.5 * p
        spheres.append(
            MarkerOut(
                marker_id=k,
                kind="sphere",
                goal_name=goal.name,
                x_m=goal.x,
                y_m=goal.y,
                z_m=0.0,
                scale_m=0.4 + 1.2 * p,
                rgba=(rb, 0.6 + 0.3 * p, rb, 0.5 + 0.5 * p),
            )
        )
        labels.append(
            MarkerOut(
                marker_id=n + k,
                kind="text",
                goal_name=goal.name,
                x_m=goal.x,
                y_m=goal.y,
                z_m=1.0,
                scale_m=0.5,
                rgba=(1.0, 1.0, 1.0, 1.0),
                text=f"{goal.name} {100.0 * p:.0f}%",
            )
        )
    return tuple(spheres + labels)


class _CancelledError(Exception):
    """The core was closed while a map was being processed."""


class NodeCore:
    """The node's state and decisions, thread-safe, with no ROS dependency.

    Parameters
    ----------
    config : NodeConfig
    observer_factory : callable, optional
        ``(grid, goals) -> observe``, run on the worker thread. Default: the path-length fields
        of :mod:`boir.fields`, solved in a child process (the solve takes tens of seconds and
        most of the memory on a large map; the child is stopped at once by :meth:`close`, and
        the node process only loads the solved fields).
    log : LogSink, optional
        Where to log (rospy/rclpy adapters in the nodes; Python logging by default).
    synchronous : bool
        Process maps in the calling thread (tests and doctests); a node leaves it False.
    transform : TransformLookup, optional
        Frame lookup (tf) for poses and clicks not in the map frame; without it they are dropped.

    Notes
    -----
    All public methods may be called from any thread. None of them raises on bad messages;
    they log and return None.
    """

    def __init__(
        self,
        config: NodeConfig,
        *,
        observer_factory: ObserverFactory | None = None,
        log: LogSink | None = None,
        synchronous: bool = False,
        transform: TransformLookup | None = None,
    ) -> None:
        self.config = config
        self.log: LogSink = log or PythonLog()
        self._factory = observer_factory
        self.transform = transform
        self._map_frame = norm_frame(config.map_frame)
        self._lock = threading.RLock()  # guards the recogniser, the observer and the clock
        self._observer: Observe | None = None
        self._map_generation = 0  # maps received
        self._ready_generation = 0  # generation of the fields in use
        self.stream = config.make_stream(self._observe)
        self._latest_pose: PoseIn | None = None
        self._dropped = 0  # poses that got no belief because no map was ready
        self._frame_drops: dict[tuple[str, str], int] = {}
        self._last_t: float | None = None  # time of the last update (arrival order)
        self._clock_t: float | None = None  # last /clock time
        self._synchronous = synchronous
        self._pending: tuple[int, MapIn] | None = None
        self._goals: tuple[Goal, ...] = tuple(config.goals)  # the goal set in the stream's order
        self._grid: OccupancyGrid | None = None  # the map of the fields in use
        self._pending_goals: tuple[tuple[Goal, ...], float | None, str] | None = None
        self._wake = threading.Condition()
        self._closed = False
        self._child: subprocess.Popen[bytes] | None = (
            None  # the field-solving process, while one runs
        )
        self._cache_dir: str | None = None
        self._map_ready = threading.Event()
        self._worker: threading.Thread | None = None
        if not synchronous:
            self._worker = threading.Thread(target=self._work, name="boir-fields", daemon=True)
            self._worker.start()

    # -- map -------------------------------------------------------------------------------
    @property
    def map_ready(self) -> bool:
        """Whether fields of some map are in use."""
        return self._map_ready.is_set()

    def wait_for_map(self, timeout_s: float | None = None) -> bool:
        """Block until the first map's fields are ready (not for callbacks); True if ready."""
        return self._map_ready.wait(timeout_s)

    def on_map(self, msg: MapIn) -> None:
        """Accept a map; its fields are computed on the worker thread (never here)."""
        if norm_frame(msg.frame_id) not in (self._map_frame, ""):
            self.log.warning(
                f"map in frame {msg.frame_id!r}, not the map frame {self._map_frame!r}: dropped"
            )
            return
        with self._wake:
            if self._closed:
                return
            self._map_generation += 1
            # Only the newest waiting map matters: an older one would be replaced at once.
            self._pending = (self._map_generation, msg)
            self._wake.notify()
        if self._synchronous:
            self._process_pending()

    def set_grid(self, grid: OccupancyGrid) -> None:
        """Use a ready grid (e.g. from a map file), through the same path as a map message."""
        self.on_map(
            MapIn(
                data=grid.occupancy.ravel(),
                width=grid.cols,
                height=grid.rows,
                resolution_m=grid.resolution_m,
                origin_x_m=grid.origin_x_m,
                origin_y_m=grid.origin_y_m,
                frame_id=self._map_frame,
            )
        )

    def _work(self) -> None:
        while True:
            with self._wake:
                while self._pending is None and self._pending_goals is None and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
            self._process_pending()
            self._process_goals()

    def _solve(self, grid: OccupancyGrid, goals: Sequence[Goal] | None = None) -> Observe:
        """The observer of a grid (for ``goals``, the goal set in use by default): the factory
        here, or the fields from a child process."""
        if goals is None:
            with self._lock:
                goals = self._goals
        if self._factory is not None:
            return self._factory(grid, goals)
        from boir.ros import fieldsolver

        with self._wake:
            if self._cache_dir is None:
                self._cache_dir = tempfile.mkdtemp(prefix="boir-fields-")
            cache = self._cache_dir
        # Each map gets its own folder, so a replaced map's fields never linger.
        folder = Path(tempfile.mkdtemp(dir=cache))
        job = (grid, tuple(goals), self.config.costmap, self.config.metric)
        try:
            with (folder / fieldsolver.JOB_FILE).open("wb") as f:
                pickle.dump(job, f, protocol=pickle.HIGHEST_PROTOCOL)
            # The child must import this very boir, wherever it came from: its folder goes
            # first on the child's path, unless it is a site folder (which must not shadow
            # the standard library; the child finds boir there anyway).
            here = str(Path(fieldsolver.__file__).resolve().parents[2])
            add = (
                f"sys.path.append({here!r})"
                if Path(here).name.endswith("-packages")
                else f"sys.path.insert(0, {here!r})"
            )
            bootstrap = (
                f"import sys; {add}; "
                "from boir.ros.fieldsolver import main; sys.exit(main(sys.argv[1:]))"
            )
            with self._wake:
                if self._closed:
                    raise _CancelledError
                child = subprocess.Popen(
                    [sys.executable, "-c", bootstrap, str(folder)],
                    stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
                self._child = child
            self.log.info(f"path-length fields being solved by process {child.pid}")
            try:
                while child.poll() is None:
                    if self._closed:
                        raise _CancelledError
                    time.sleep(0.05)
            finally:
                with self._wake:
                    self._child = None
                _stop_child(child)
            if child.returncode != 0:
                error = folder / fieldsolver.ERROR_FILE
                text = (
                    error.read_text(encoding="utf-8")
                    if error.exists()
                    else f"the field solver exited with status {child.returncode}"
                )
                raise MapError(text)
            if self._closed:
                raise _CancelledError
            # Solved: loading the cached fields costs a fraction of solving them.
            return fieldsolver.build_observer(*job, folder)
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    def _process_pending(self) -> None:
        with self._wake:
            job, self._pending = self._pending, None
        if job is None:
            return
        generation, msg = job
        try:
            grid = OccupancyGrid.from_flat(
                np.asarray(msg.data),
                int(msg.width),
                int(msg.height),
                float(msg.resolution_m),
                float(msg.origin_x_m),
                float(msg.origin_y_m),
                float(msg.origin_yaw_rad),
                source=f"map #{generation}",
            )
            self.log.info(
                f"map #{generation} received ({grid.cols}×{grid.rows} cells): computing the "
                "path-length fields"
            )
            with self._lock:
                goals = self._goals
            observer = self._solve(grid, goals)
        except _CancelledError:
            return
        except Exception as err:  # a bad map must never stop the worker
            if self._closed:
                return
            self.log.error(
                f"map #{generation} ({msg.width}×{msg.height}) cannot be used: "
                f"{' '.join(str(err).split())}; keeping the previous map"
            )
            return
        with self._lock:
            if generation < self._ready_generation:
                return  # a newer map won the race
            if goals != self._goals:
                # The goal set changed while this map's fields were solved: solve again.
                with self._wake:
                    if self._pending is None:
                        self._pending = (generation, msg)
                        self._wake.notify()
                return
            self._observer = observer
            self._grid = grid
            self._ready_generation = generation
            dropped, self._dropped = self._dropped, 0
        first = not self._map_ready.is_set()
        self._map_ready.set()
        self.log.info(
            f"map #{generation} ready ({grid.cols}×{grid.rows} cells at "
            f"{grid.resolution_m} m){'' if first else '; replaced the previous map'}"
            + (f"; {dropped} poses arrived before it and got no belief" if dropped else "")
        )

    def _observe(self, x_m: float, y_m: float, yaw_rad: float) -> Any:
        observer = self._observer
        assert observer is not None  # update() is only called with a map ready
        return observer(x_m, y_m, yaw_rad)

    # -- time ------------------------------------------------------------------------------
    def _clock(self, t_s: float) -> float:
        """The time of an update, in arrival order (called under the lock).

        Header stamps come from different clocks: AMCL stamps a pose with its laser scan's
        time, RViz stamps a click with "now", so a stamp may be a little older than the last
        one. Within ``time_jump_tolerance_s`` that is arrival order winning over the stamp: the
        update is taken at the last time. A larger jump back is a new run (a bag loop, a
        simulation restart): the old run's belief says nothing about it, so it is reset.
        """
        last = self._last_t
        if last is not None and t_s < last:
            if last - t_s > self.config.time_jump_tolerance_s:
                self.log.warning(
                    f"time went back from {last:.3f} s to {t_s:.3f} s (more than "
                    f"{self.config.time_jump_tolerance_s:g} s): belief reset"
                )
                self.stream.reset()
            else:
                t_s = last
        self._last_t = t_s
        return t_s

    def on_clock(self, t_s: float) -> None:
        """``/clock`` (simulated time): a jump back is a restart, which resets the belief once."""
        try:
            t = float(t_s)
            if not math.isfinite(t):
                return
            with self._lock:
                previous, self._clock_t = self._clock_t, t
                if previous is None or t >= previous:
                    return
                # An update may already have seen the new time (and reset): not twice.
                if self._last_t is not None and self._last_t > t:
                    self.log.warning(
                        f"/clock went back from {previous:.3f} s to {t:.3f} s: belief reset"
                    )
                    self.stream.reset()
                    self._last_t = None
        except Exception as err:
            self.log.error(f"clock message dropped: {err}")

    # -- poses and clicks ------------------------------------------------------------------
    def _frame_drop(self, what: str, frame_id: str, reason: str) -> None:
        key = (what, frame_id)
        n = self._frame_drops.get(key, 0) + 1
        self._frame_drops[key] = n
        if n % _DROP_LOG_EVERY == 1:
            self.log.warning(
                f"{what} in frame {frame_id!r}, not the map frame {self._map_frame!r}: "
                f"{reason}: dropped" + (f" ({n} so far)" if n > 1 else "")
            )

    def _in_map(
        self, what: str, t_s: float, x_m: float, y_m: float, yaw_rad: float, frame_id: str
    ) -> tuple[float, float, float] | None:
        """The pose in the map frame, or None (logged) if it cannot be used."""
        values = (t_s, x_m, y_m, yaw_rad)
        if not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in values
        ):
            self.log.warning(f"{what}: non-finite values {values}: dropped")
            return None
        frame = norm_frame(frame_id)
        if frame in (self._map_frame, ""):
            return x_m, y_m, yaw_rad
        if self.transform is None:
            self._frame_drop(what, frame_id, "no tf (install python3-tf2-ros)")
            return None
        try:
            origin = self.transform(self._map_frame, frame, float(t_s))
        except Exception as err:  # a lookup must never take the node down
            origin = None
            self.log.error(f"transform {frame!r} → {self._map_frame!r} failed: {err}")
        if origin is None:
            self._frame_drop(what, frame_id, "no transform to it is known")
            return None
        return transform_pose_2d(x_m, y_m, yaw_rad, origin)

    def on_pose(self, msg: PoseIn) -> BeliefOut | None:
        """Take a pose; with ``rate_hz == 0`` advance the filter and return the new belief."""
        try:
            pose = self._in_map("pose", msg.t_s, msg.x_m, msg.y_m, msg.yaw_rad, msg.frame_id)
            if pose is None:
                return None
            in_map = PoseIn(msg.t_s, *pose, frame_id=self._map_frame)
            with self._lock:
                self._latest_pose = in_map
            if self.config.rate_hz > 0:
                return None
            return self._update(in_map, msg.t_s)
        except Exception as err:  # the node must survive anything a message can do
            self.log.error(f"pose dropped: {err}")
            return None

    def tick(self, t_s: float) -> BeliefOut | None:
        """Timer callback (``rate_hz > 0``): update with the latest pose at time ``t_s``."""
        try:
            with self._lock:
                pose = self._latest_pose
            if pose is None:
                return None
            return self._update(pose, t_s)
        except Exception as err:
            self.log.error(f"update at {t_s} s failed: {err}")
            return None

    def _update(self, pose: PoseIn, t_s: float) -> BeliefOut | None:
        with self._lock:
            if self._observer is None:
                self._dropped += 1
                if self._dropped == 1:
                    # Once, not per pose: the map's fields can take tens of seconds.
                    self.log.info(
                        "no map yet (not received, or its fields are being computed): "
                        "poses get no belief until one is ready"
                    )
                return None
            t = self._clock(float(t_s))
            try:
                belief = self.stream.update(pose.x_m, pose.y_m, pose.yaw_rad, t)
            except BoirError as err:
                self.log.warning(f"pose at {t:.3f} s dropped: {err}")
                return None
            probs = tuple(float(p) for p in belief.probabilities)
            return BeliefOut(
                t_s=t,
                goal_names=belief.goal_names,
                probabilities=probs,
                most_probable=belief.most_probable,
                markers=goal_markers(self.stream.goals, probs),
            )

    def on_click(self, msg: ClickIn) -> str | None:
        """Take a click; returns the selected goal's name, or None (too far, bad message).

        The click applies at the next update whatever its stamp: its stamp comes from another
        clock than the poses' (RViz's "now"), so it neither moves nor resets the time.
        """
        try:
            point = self._in_map("click", msg.t_s, msg.x_m, msg.y_m, 0.0, msg.frame_id)
            if point is None:
                return None
            x, y, _ = point
            with self._lock:
                goal = self.stream.click((x, y))
            if goal is None:
                self.log.warning(
                    f"click at ({x:.2f}, {y:.2f}) is more than "
                    f"{self.config.click_radius_m} m from every goal: ignored"
                )
            else:
                self.log.info(f"click selects goal {goal!r}")
            return goal
        except Exception as err:
            self.log.error(f"click dropped: {err}")
            return None

    def reset(self) -> None:
        """Back to the uniform belief (keeps the map)."""
        with self._lock:
            self.stream.reset()
            self._last_t = None

    @property
    def belief(self) -> BeliefOut:
        """The current belief (uniform before the first update)."""
        with self._lock:
            b = self.stream.belief
            probs = tuple(float(p) for p in b.probabilities)
            return BeliefOut(
                t_s=b.t_s,
                goal_names=b.goal_names,
                probabilities=probs,
                most_probable=b.most_probable,
                markers=goal_markers(self.stream.goals, probs),
            )

    # -- goal sets -------------------------------------------------------------------------
    @property
    def goals(self) -> tuple[Goal, ...]:
        """The goal set in use, in the belief's order."""
        with self._lock:
            return self._goals

    def on_goals(self, text: str, t_s: float | None = None, source: str = "~goals") -> bool:
        """Replace the goal set by a goal-file YAML document (the ``~goals`` topic's String).

        Goals are matched by name: a goal that stays keeps its probability (and takes the new
        coordinates), a new goal enters with 1/N_new, a goal that is not in the document leaves.
        The fields of the new set are solved on the worker thread (or here when synchronous);
        the belief changes when they are ready. Returns False (and logs why) for a document that
        cannot be used: not YAML, not a goal file, fewer than two goals, or a goal in a
        different frame.
        """
        from boir.io.goals import parse_goals

        try:
            goal_set = parse_goals(text, source=source)
        except BoirError as err:
            self.log.error(f"goal set dropped: {' '.join(str(err).split())}")
            return False
        if norm_frame(goal_set.frame_id) not in (self._map_frame, ""):
            self.log.error(
                f"goal set in frame {goal_set.frame_id!r}, not the map frame "
                f"{self._map_frame!r}: dropped"
            )
            return False
        if t_s is not None and not (isinstance(t_s, (int, float)) and math.isfinite(t_s)):
            self.log.error(f"goal set at time {t_s!r}: not a finite time; dropped")
            return False
        with self._wake:
            self._pending_goals = (tuple(goal_set.goals), t_s, source)
            self._wake.notify()
        if self._synchronous:
            self._process_goals()
        return True

    def _process_goals(self) -> None:
        with self._wake:
            job, self._pending_goals = self._pending_goals, None
        if job is None:
            return
        wanted, _stamp_s, source = job  # arrival order: the stamp is not used
        with self._lock:
            old = self._goals
            grid = self._grid
        by_name = {g.name: g for g in wanted}
        # The stream's order after the change: the goals that stay, then the new ones.
        kept = tuple(by_name[g.name] for g in old if g.name in by_name)
        added = tuple(g for g in wanted if g.name not in {k.name for k in kept})
        removed = [g.name for g in old if g.name not in by_name]
        goals = kept + added
        try:
            observer = None if grid is None else self._solve(grid, goals)
        except Exception as err:  # a bad goal must never stop the worker
            self.log.error(
                f"goal set from {source} cannot be used: {' '.join(str(err).split())}; "
                "keeping the previous goals"
            )
            return
        with self._lock:
            if self._grid is not grid:
                # A new map arrived meanwhile; its job solves the fields for the new goals.
                observer = None if self._grid is None else self._solve(self._grid, goals)
            # Arrival order (see the module notes): the change happens at the last update's time.
            t = self._last_t if self._last_t is not None else 0.0
            # As the trial replay (recognizers.run) and boir recognize do it: removals first, so
            # that a new goal enters at 1/N of the new set; additions first only where the
            # removals would leave fewer goals than the recogniser needs.
            needs = int(getattr(self.stream.recognizer, "min_goals", 2))
            removals_first = len(old) - len(removed) >= needs
            try:
                if removals_first:
                    for name in removed:
                        self.stream.remove_goal(name, t, observe=self._observe)
                for goal in added:
                    self.stream.add_goal(goal, t, observe=self._observe)
                if not removals_first:
                    for name in removed:
                        self.stream.remove_goal(name, t, observe=self._observe)
            except BoirError as err:
                self.log.error(f"goal set from {source}: {err}; resetting to it")
                self._goals = goals
                self._observer = observer
                self._rebuild_stream()
                return
            self._goals = goals
            if observer is not None:
                self._observer = observer
            if self.stream.goal_names != tuple(g.name for g in goals):  # pragma: no cover
                self._rebuild_stream()
        self.log.info(
            f"goal set from {source}: {', '.join(g.name for g in goals)}"
            + (f" (added {', '.join(g.name for g in added)})" if added else "")
            + (f" (removed {', '.join(removed)})" if removed else "")
        )

    def _rebuild_stream(self) -> None:
        # Called under the lock: a fresh stream over the current goal set (uniform belief).
        self.stream = self.config.make_stream(self._observe, self._goals)

    def close(self, timeout_s: float = 1.0) -> None:
        """Stop at once: the field solver's child process (by its PID), then the worker."""
        with self._wake:
            self._closed = True
            self._pending = None
            child = self._child
            self._wake.notify_all()
        if child is not None:
            _stop_child(child)
        if self._worker is not None and self._worker is not threading.current_thread():
            self._worker.join(timeout=timeout_s)
        if self._cache_dir is not None:
            shutil.rmtree(self._cache_dir, ignore_errors=True)


def _stop_child(child: subprocess.Popen[bytes]) -> None:
    """Stop one child process by its PID: SIGTERM, then SIGKILL."""
    if child.poll() is not None:
        return
    for stop in (child.terminate, child.kill):
        with contextlib.suppress(ProcessLookupError):
            stop()
        try:
            child.wait(1.0)
            return
        except subprocess.TimeoutExpired:
            continue
