"""The logic of boir's ROS nodes, with no ROS in it: plain data in, plain data out.

Both nodes (:mod:`boir.ros.ros1`, :mod:`boir.ros.ros2`) turn their messages into the small
records below, call :class:`NodeCore` and turn what it returns back into messages. Everything a
node decides is decided here, so it is tested here, without a ROS installation:

* **Maps** (:class:`MapIn`, an ``OccupancyGrid`` as a flat array plus metadata) are handed to a
  worker thread that computes the path-length fields of every goal; a callback never waits for
  that. When the fields are ready they replace the old ones under a lock, so an update uses
  either the old map's fields or the new map's, never a mix. A map that cannot be used (wrong
  frame, a goal in an obstacle, malformed data) is logged and the old one stays.
* **Poses** (:class:`PoseIn`) arriving before the first map is ready are dropped with a log line.
  Otherwise each pose (or, with ``rate_hz``, each :meth:`NodeCore.tick`) advances the filter and
  returns a :class:`BeliefOut`: the belief with the goal names, the most probable goal, and
  marker descriptions (:class:`MarkerOut`) sized and coloured by probability.
* **Clicks** (:class:`ClickIn`, a map point) select the nearest goal within ``click_radius_m``
  and take effect at the next update.
* **Time** going backwards (a bag played in a loop, a simulation reset) resets the belief.
* **Goal sets** (:meth:`NodeCore.on_goals`, a goal-file YAML document as the ``~goals`` topic
  carries it) replace the goals at run time, by name: goals that stay keep their belief, new ones
  enter with 1/N, missing ones leave (their mass renormalised over the rest). The new goals'
  fields are solved on the worker thread; until they are ready the node keeps updating over the
  old goal set.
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

import logging
import math
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Protocol

import numpy as np

from boir.errors import BoirError, GoalError, ParameterError
from boir.grid import OccupancyGrid, costmap_named
from boir.io.goals import goals_from
from boir.methods import get_method
from boir.params import DEFAULT_AIRM_WINDOW_S, BOIRParams
from boir.ros.limits import MAX_RATE_HZ, check_click_radius
from boir.ros.messages import POSE_TYPE_NAMES, norm_frame
from boir.stream import Observe, StreamingRecognizer
from boir.trial import Goal

__all__ = [
    "POSE_TYPES",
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
]

#: Pose message types a node can subscribe to (short names, as the ``pose_type`` parameter).
POSE_TYPES: tuple[str, ...] = tuple(POSE_TYPE_NAMES)

#: ``(grid, goals) -> observe``: builds the pose observer of a map (runs on the worker thread).
ObserverFactory = Callable[[OccupancyGrid, Sequence[Goal]], Observe]

# A pose stream at 10-50 Hz before the map arrives would flood the log; say it once, then
# every this many drops.
_DROP_LOG_EVERY = 50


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
class PoseIn:
    """A robot pose: ``geometry_msgs/PoseWithCovarianceStamped``, ``PoseStamped`` or Odometry."""

    t_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    frame_id: str = ""


@dataclass(frozen=True)
class ClickIn:
    """An operator click: a map point (``PointStamped`` or a ``PoseStamped`` nav goal)."""

    t_s: float
    x_m: float
    y_m: float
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
        """The goal names as the ``Float32MultiArray`` layout label (comma-joined)."""
        return ",".join(self.goal_names)


# ---- configuration -------------------------------------------------------------------------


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
        BOIR's parameters (:class:`boir.params.BOIRParams`).
    rbii1_rate_per_m, ecf_heading_gain : float
        Baselines' parameters.
    click_radius_m : float
        A click selects the nearest goal within this distance (4 m; positive, finite).
    map_frame : str
        Frame of goals and map; poses and clicks in other frames are dropped.
    rate_hz : float
        0: update on every pose message; > 0: update on a timer at this rate with the latest
        pose (the authors ran 4 Hz), at most :data:`boir.ros.limits.MAX_RATE_HZ` (1000 Hz).
    costmap : {"ros", "erl"}
        Costmap settings of the path-length fields: ROS defaults or the paper's experiment.
    metric : str
        Path metric of the fields (``"cost"``, ``"geodesic"``, ``"euclidean"``).
    pose_topic, pose_type, map_topic, map_file, clicked_point_topic, nav_goal_topic : str
        Inputs; an empty click topic is not subscribed; a non-empty ``map_file`` replaces the
        map topic.
    belief_topic, goal_topic, marker_topic : str
        Outputs.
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
    map_frame: str = "map"
    rate_hz: float = 0.0
    costmap: str = "ros"
    metric: str = "cost"
    pose_topic: str = "/amcl_pose"
    pose_type: str = "PoseWithCovarianceStamped"
    map_topic: str = "/map"
    map_file: str = ""
    clicked_point_topic: str = "/clicked_point"
    nav_goal_topic: str = "/move_base_simple/goal"
    belief_topic: str = "/boir/belief"
    goal_topic: str = "/boir/most_probable_goal"
    marker_topic: str = "/boir/markers"
    extra: Mapping[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "goals", goals_from(self.goals, "parameter goals"))
        if len(self.goals) < 2:
            raise GoalError(f"goals: expected at least 2 goals, got {len(self.goals)}")
        get_method(self.method)  # ParameterError listing the registered methods
        if self.pose_type not in POSE_TYPES:
            raise ParameterError(
                f"pose_type {self.pose_type!r}: expected one of {', '.join(POSE_TYPES)}"
            )
        costmap_named(self.costmap)  # ParameterError naming the known costmaps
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
        if any("," in g.name for g in self.goals):
            raise GoalError(
                "goal names must not contain ',' (it separates them in the belief layout label)"
            )
        self.boir_params()  # validate now, not at the first pose

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> NodeConfig:
        """Build from a mapping of ROS parameters; unknown names are a ParameterError.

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
        known = {f for f in cls.__dataclass_fields__ if f != "extra"}
        unknown = sorted(set(params) - known)
        if unknown:
            raise ParameterError(
                f"unknown parameters {', '.join(unknown)}; known: {', '.join(sorted(known))}"
            )
        kwargs: dict[str, Any] = {}
        for name, value in params.items():
            default = cls.__dataclass_fields__[name].default
            if name == "goals":
                kwargs[name] = value
            elif isinstance(default, float):
                try:
                    kwargs[name] = float(value)
                except (TypeError, ValueError):
                    raise ParameterError(
                        f"parameter {name}: expected a number, got {value!r}"
                    ) from None
            else:
                kwargs[name] = str(value)
        return cls(**kwargs)

    def boir_params(self) -> BOIRParams:
        """BOIR's parameters."""
        return BOIRParams(
            weight_angle=self.weight_angle,
            weight_path=self.weight_path,
            path_max_m=self.path_max_m,
            switch_probability=self.switch_probability,
        )

    def make_stream(
        self, observe: Observe, goals: Sequence[Goal] | None = None
    ) -> StreamingRecognizer:
        """The streaming recogniser these parameters describe (over ``goals`` if given)."""
        return StreamingRecognizer(
            observe,
            self.goals if goals is None else goals,
            method=self.method,
            boir=self.boir_params(),
            airm_window_s=self.airm_window_s,
            activated_belief=self.activated_belief,
            threshold_belief=self.threshold_belief,
            click_radius_m=self.click_radius_m,
            on_time_jump="reset",
            rbii1_rate_per_m=self.rbii1_rate_per_m,
            ecf_heading_gain=self.ecf_heading_gain,
        )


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


# ---- the core ------------------------------------------------------------------------------


class NodeCore:
    """The node's state and decisions, thread-safe, with no ROS dependency.

    Parameters
    ----------
    config : NodeConfig
    observer_factory : callable, optional
        ``(grid, goals) -> observe``; default: path-length fields (:mod:`boir.observe`).
    log : LogSink, optional
        Where to log (rospy/rclpy adapters in the nodes; Python logging by default).
    synchronous : bool
        Compute map fields in the calling thread (tests and doctests); a node leaves it False.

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
    ) -> None:
        self.config = config
        self.log: LogSink = log or PythonLog()
        self._factory = observer_factory or default_observer_factory(config)
        self._map_frame = norm_frame(config.map_frame)
        self._lock = threading.RLock()  # guards the recogniser, the observer and the clock
        self._observer: Observe | None = None
        self._map_generation = 0  # maps received
        self._ready_generation = 0  # generation of the fields in use
        self.stream = config.make_stream(self._observe)
        self._latest_pose: PoseIn | None = None
        self._dropped = 0
        self._last_t: float | None = None
        self._synchronous = synchronous
        self._pending: tuple[int, MapIn] | None = None
        self._goals: tuple[Goal, ...] = tuple(config.goals)  # the goal set in the stream's order
        self._grid: OccupancyGrid | None = None  # the map of the fields in use
        self._pending_goals: tuple[tuple[Goal, ...], float | None, str] | None = None
        self._wake = threading.Condition()
        self._closed = False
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
            with self._lock:
                goals = self._goals
            observer = self._factory(grid, goals)
        except Exception as err:  # a bad map must never stop the worker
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
        first = not self._map_ready.is_set()
        self._map_ready.set()
        self.log.info(
            f"map #{generation} ready ({grid.cols}×{grid.rows} cells at "
            f"{grid.resolution_m} m){'' if first else '; replaced the previous map'}"
        )

    def _observe(self, x_m: float, y_m: float, yaw_rad: float) -> Any:
        observer = self._observer
        assert observer is not None  # update() is only called with a map ready
        return observer(x_m, y_m, yaw_rad)

    # -- poses and clicks ------------------------------------------------------------------
    def _usable(self, what: str, t_s: float, values: Sequence[float], frame_id: str) -> bool:
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (t_s, *values)):
            self.log.warning(f"{what}: non-finite values {(t_s, *values)}: dropped")
            return False
        if norm_frame(frame_id) not in (self._map_frame, ""):
            self.log.warning(
                f"{what} in frame {frame_id!r}, not the map frame {self._map_frame!r}: dropped"
            )
            return False
        return True

    def _check_clock(self, t_s: float) -> None:
        # Called under the lock. A bag loop or simulation reset moves time backwards; the
        # belief from the old run says nothing about the new one.
        if self._last_t is not None and t_s < self._last_t:
            self.log.warning(
                f"time went back from {self._last_t:.3f} s to {t_s:.3f} s: belief reset"
            )
            self.stream.reset()
        self._last_t = t_s

    def on_pose(self, msg: PoseIn) -> BeliefOut | None:
        """Take a pose; with ``rate_hz == 0`` advance the filter and return the new belief."""
        try:
            if not self._usable("pose", msg.t_s, (msg.x_m, msg.y_m, msg.yaw_rad), msg.frame_id):
                return None
            with self._lock:
                self._latest_pose = msg
            if self.config.rate_hz > 0:
                return None
            return self._update(msg, msg.t_s)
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
                if self._dropped % _DROP_LOG_EVERY == 1:
                    self.log.info(
                        f"no map yet: pose at {t_s:.3f} s dropped ({self._dropped} so far)"
                    )
                return None
            self._check_clock(float(t_s))
            try:
                belief = self.stream.update(pose.x_m, pose.y_m, pose.yaw_rad, float(t_s))
            except BoirError as err:
                self.log.warning(f"pose at {t_s:.3f} s dropped: {err}")
                return None
            probs = tuple(float(p) for p in belief.probabilities)
            return BeliefOut(
                t_s=float(t_s),
                goal_names=belief.goal_names,
                probabilities=probs,
                most_probable=belief.most_probable,
                markers=goal_markers(self.stream.goals, probs),
            )

    def on_click(self, msg: ClickIn) -> str | None:
        """Take a click; returns the selected goal's name, or None (too far, bad message)."""
        try:
            if not self._usable("click", msg.t_s, (msg.x_m, msg.y_m), msg.frame_id):
                return None
            with self._lock:
                self._check_clock(float(msg.t_s))
                goal = self.stream.click((msg.x_m, msg.y_m), float(msg.t_s))
            if goal is None:
                self.log.warning(
                    f"click at ({msg.x_m:.2f}, {msg.y_m:.2f}) is more than "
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
        wanted, t_s, source = job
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
            observer = None if grid is None else self._factory(grid, goals)
        except Exception as err:  # a bad goal must never stop the worker
            self.log.error(
                f"goal set from {source} cannot be used: {' '.join(str(err).split())}; "
                "keeping the previous goals"
            )
            return
        with self._lock:
            if self._grid is not grid:
                # A new map arrived meanwhile; its job solves the fields for the new goals.
                observer = None if self._grid is None else self._factory(self._grid, goals)
            t = float(t_s) if t_s is not None else (self._last_t or 0.0)
            if self._last_t is not None and t < self._last_t:
                t = self._last_t
            try:
                for goal in added:
                    self.stream.add_goal(goal, t, observe=self._observe)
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

    def close(self) -> None:
        """Stop the worker thread."""
        with self._wake:
            self._closed = True
            self._wake.notify_all()
        if self._worker is not None:
            self._worker.join(timeout=5.0)
