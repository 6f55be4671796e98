"""A node's configuration: :class:`NodeConfig` (the ROS parameters, validated at start-up),
ROS 2 parameter files, topic names and where each parameter came from."""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from boir.errors import BoirError, GoalError, ParameterError
from boir.filters.config import MethodConfig
from boir.filters.methods import (
    BUILT_IN_METHODS,
    get_method,
    method_names,
    node_parameter_defaults,
)
from boir.filters.params import MethodParams
from boir.geometry.fields import METRICS
from boir.geometry.grid import costmap_named
from boir.io.goals import goals_from
from boir.io.yamlfile import load_yaml_file
from boir.ros.limits import MAX_RATE_HZ, check_click_radius
from boir.ros.messages import (
    check_goal_names,
)
from boir.ros.records import POSE_TYPES, ObserverFactory
from boir.stream import Observe, StreamingRecognizer
from boir.trial import Goal

#: Parameters rclpy declares on every node itself (Jazzy and Iron add
#: ``start_type_description_service``); ``qos_overrides.*`` are rclpy's too.
ROS2_OWN_PARAMETERS: frozenset[str] = frozenset({"use_sim_time", "start_type_description_service"})
_ROS2_OWN_PREFIXES = ("qos_overrides.",)


# The topic value that disables an optional topic (an empty value cannot be given as a ROS 1
# command-line parameter).
_DISABLED = "none"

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


#: The node parameters of the built-in methods and their defaults, from the parameter classes.
_METHOD_DEFAULTS: Mapping[str, float] = node_parameter_defaults()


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
        BOIR's parameters (:class:`boir.filters.params.BOIRParams`); every method takes the
        parameters it has (:meth:`method_params`).
    rbii1_rate_per_m, ecf_heading_gain : float
        Baselines' parameters. These nine are the node names the built-in methods' parameter
        classes declare (:attr:`boir.filters.params.ParamSpec.node_name`), with those classes'
        defaults (the first built-in method's that has the name: BOIR's, AIRM's, RBII-1's,
        ECF's); ``boir methods`` lists them.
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
    # The methods' parameters, as the registry names them for nodes (ParamSpec.node_name),
    # with the defaults of their parameter classes (node_parameter_defaults).
    airm_window_s: float = _METHOD_DEFAULTS["airm_window_s"]
    activated_belief: float = _METHOD_DEFAULTS["activated_belief"]
    threshold_belief: float = _METHOD_DEFAULTS["threshold_belief"]
    weight_angle: float = _METHOD_DEFAULTS["weight_angle"]
    weight_path: float = _METHOD_DEFAULTS["weight_path"]
    path_max_m: float = _METHOD_DEFAULTS["path_max_m"]
    switch_probability: float = _METHOD_DEFAULTS["switch_probability"]
    rbii1_rate_per_m: float = _METHOD_DEFAULTS["rbii1_rate_per_m"]
    ecf_heading_gain: float = _METHOD_DEFAULTS["ecf_heading_gain"]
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

        Built through the registry (:func:`boir.filters.methods.get_method`): each node parameter
        goes to the field of the same meaning (:data:`METHOD_PARAMETERS`) if the method has one;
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
        (:meth:`boir.filters.config.MethodConfig.with_file`, as ``boir evaluate --params``).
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
        """A registered method's parameter object from the node's single parameters (those of
        its node names the node has: a method registered beyond the built-ins takes its own
        parameters through ``params_file``)."""
        spec = get_method(method)
        own = self.parameter_names()
        return spec.params(
            {
                field_name: getattr(self, node_name)
                for node_name, field_name in spec.node_names.items()
                if node_name in own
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
            # A variant runs its base's model under its own name (boir.filters.config.Variant).
            method=self.method_config().recognizer(self.method),
            click_radius_m=self.click_radius_m,
            # The core orders time itself (NodeCore._clock), so the stream never sees a jump.
            on_time_jump="raise",
        )


#: Node parameter → the field of the same meaning in the methods' parameter objects, as the
#: built-in methods declare them (:attr:`boir.filters.methods.Method.node_names`); a method
#: takes the ones it has.
METHOD_PARAMETERS: Mapping[str, str] = {
    node_name: field_name
    for name in BUILT_IN_METHODS
    for node_name, field_name in get_method(name).node_names.items()
}

#: The ROS 2 node's defaults where they differ from ROS 1's.
ROS2_DEFAULTS: Mapping[str, Any] = {"nav_goal_topic": "goal_pose"}


def is_ros2_own_parameter(name: str) -> bool:
    """Whether rclpy declared the parameter itself (see :data:`ROS2_OWN_PARAMETERS`)."""
    return name in ROS2_OWN_PARAMETERS or name.startswith(_ROS2_OWN_PREFIXES)


def default_observer_factory(config: NodeConfig) -> ObserverFactory:
    """Path-length fields on the map with the configured costmap and metric."""
    from boir.geometry.observe import make_observer_factory

    return make_observer_factory(config.costmap, config.metric)
