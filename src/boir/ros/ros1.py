"""``boir-ros1``: the live intent-recognition node for ROS 1 (rospy), a thin binding over core.

Subscribes to the robot pose, the map (latched ``map``, or a map file) and operator clicks;
publishes the belief (``std_msgs/Float32MultiArray``, goal names in the layout label), the same
belief stamped (``sensor_msgs/JointState``: goal names in ``name``, probabilities in
``position``), the most probable goal (``std_msgs/String``) and
``visualization_msgs/MarkerArray`` for RViz. Everything it decides is decided by
:class:`boir.ros.node.NodeCore`; this file only converts messages and wires ROS.

Parameters are private ROS parameters named as :class:`boir.ros.config.NodeConfig`'s fields::

    boir-ros1 _goals:=goals.yaml _method:=BOIR-AIRM _rate_hz:=4

or, in a launch file (``launch/boir.launch``), ``<rosparam command="load" file="..."/>``.
Parameters given on the command line are deleted from the parameter server when the node
exits, so a later start does not inherit them. Run ``python -m boir.ros.ros1`` where the
console script is not installed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from typing import Any

import boir.ros.messages as messages
from boir.errors import BoirError
from boir.ros.config import NodeConfig, describe_parameter_sources, topic_enabled
from boir.ros.node import NodeCore
from boir.ros.records import BeliefOut, ClickIn, FunctionLog, MapIn, PoseIn, TransformLookup

__all__ = ["RospyLog", "command_line_params", "main"]

# RViz's Publish Point and 2D Nav Goal clicks, as the message table names them.
_POINT_TYPE, _NAV_GOAL_TYPE = messages.CLICK_TYPES


class RospyLog(FunctionLog):
    """The core's log lines, through rospy's logger (so they reach /rosout)."""

    def __init__(self, rospy: Any) -> None:
        super().__init__(rospy.loginfo, rospy.logwarn, rospy.logerr)


def _stamp_s(rospy: Any, header: Any) -> float:
    # A zero stamp (hand-made messages, rostopic pub) means "now".
    stamp = header.stamp
    if stamp.secs == 0 and stamp.nsecs == 0:
        return float(rospy.get_time())
    return float(stamp.to_sec())


def _tf_lookup(rospy: Any) -> TransformLookup | None:
    """A tf2 lookup of frame origins, or None (with a warning) where tf2_ros is missing."""
    try:
        import tf2_ros
    except ImportError:
        rospy.logwarn(
            "boir: tf2_ros is not installed (Debian: apt install python3-tf2-ros); poses and "
            "clicks not in the map frame will be dropped"
        )
        return None
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer)

    def lookup(target: str, source: str, t_s: float) -> tuple[float, float, float] | None:
        _ = listener  # kept alive with the lookup
        try:
            try:
                found = buffer.lookup_transform(target, source, rospy.Time.from_sec(t_s))
            except tf2_ros.ExtrapolationException:
                # Not buffered for exactly that stamp (a slow tf publisher): the latest one.
                found = buffer.lookup_transform(target, source, rospy.Time(0))
        except tf2_ros.TransformException:
            return None
        return messages.origin_of(found)

    return lookup


class Ros1Node:
    """The rospy wiring of one :class:`NodeCore`."""

    def __init__(self, rospy: Any, config: NodeConfig) -> None:
        from std_msgs.msg import Float32MultiArray, MultiArrayDimension, String
        from visualization_msgs.msg import Marker, MarkerArray

        self.rospy = rospy
        self.config = config
        self.core = NodeCore(config, log=RospyLog(rospy), transform=_tf_lookup(rospy))
        self._Float32MultiArray = Float32MultiArray
        self._Dim = MultiArrayDimension
        self._String = String
        self._Marker = Marker
        self._MarkerArray = MarkerArray
        self.belief_pub = self.goal_pub = self.marker_pub = self.stamped_pub = None
        if topic_enabled(config.belief_topic):
            self.belief_pub = rospy.Publisher(config.belief_topic, Float32MultiArray, queue_size=10)
        if topic_enabled(config.belief_stamped_topic):
            try:
                from sensor_msgs.msg import JointState
            except ImportError:
                rospy.logwarn(
                    "boir: sensor_msgs is not installed (Debian: apt install "
                    "python3-sensor-msgs); the stamped belief is not published"
                )
            else:
                self._JointState = JointState
                self.stamped_pub = rospy.Publisher(
                    config.belief_stamped_topic, JointState, queue_size=10
                )
        if topic_enabled(config.goal_topic):
            self.goal_pub = rospy.Publisher(config.goal_topic, String, queue_size=10, latch=True)
        if topic_enabled(config.marker_topic):
            self.marker_pub = rospy.Publisher(config.marker_topic, MarkerArray, queue_size=2)
        pose_class = messages.message_class(config.pose_type)
        self.subs = [rospy.Subscriber(config.pose_topic, pose_class, self._on_pose, queue_size=10)]
        if config.map_file:
            from boir.io.mapfile import read_map

            self.core.set_grid(read_map(config.map_file))
        else:
            # map is latched by map_server: the subscription gets the last map at once.
            self.subs.append(
                rospy.Subscriber(
                    config.map_topic,
                    messages.message_class(messages.MAP_TYPE),
                    self._on_map,
                    queue_size=1,
                )
            )
        for topic, msgtype, on_click in (
            (config.clicked_point_topic, _POINT_TYPE, self._on_point),
            (config.nav_goal_topic, _NAV_GOAL_TYPE, self._on_nav_goal),
        ):
            if topic_enabled(topic):
                self.subs.append(
                    rospy.Subscriber(
                        topic, messages.message_class(msgtype), on_click, queue_size=10
                    )
                )
        if topic_enabled(config.goals_topic):
            # Latched by its publisher: the subscription gets the current goal set at once.
            self.subs.append(
                rospy.Subscriber(config.goals_topic, String, self._on_goals, queue_size=1)
            )
        if rospy.get_param("/use_sim_time", False):
            # Simulated time: /clock going back (a bag loop, a simulation restart) resets once.
            from rosgraph_msgs.msg import Clock

            self.subs.append(
                rospy.Subscriber(
                    "/clock", Clock, lambda m: self.core.on_clock(m.clock.to_sec()), queue_size=1
                )
            )
        self.timer = None
        if config.rate_hz > 0:
            self.timer = rospy.Timer(
                rospy.Duration(1.0 / config.rate_hz), self._on_timer, reset=True
            )

    def describe(self) -> str:
        """The topics as resolved in the node's namespace, for the start-up log line."""
        resolve = self.rospy.resolve_name
        c = self.config
        clicks = [resolve(t) for t in c.enabled_click_topics] or ["none"]
        outputs = [
            resolve(t)
            for t in (c.belief_topic, c.belief_stamped_topic, c.goal_topic, c.marker_topic)
            if topic_enabled(t)
        ]
        return (
            f"boir: {c.describe_method()} over goals {', '.join(g.name for g in c.goals)}; pose "
            f"{resolve(c.pose_topic)} ({c.pose_type}), map "
            f"{c.map_file or resolve(c.map_topic)}, clicks {', '.join(clicks)}; publishing "
            f"{', '.join(outputs) or 'nothing'}"
        )

    # -- callbacks: message → plain data → core → message ------------------------------------
    def _on_pose(self, msg: Any) -> None:
        try:
            frame_id, x_m, y_m, yaw_rad = messages.pose_of(msg, self.config.pose_type)
            data = PoseIn(
                t_s=_stamp_s(self.rospy, msg.header),
                x_m=x_m,
                y_m=y_m,
                yaw_rad=yaw_rad,
                frame_id=frame_id,
            )
        except (AttributeError, TypeError, ValueError) as err:
            self.rospy.logwarn(f"malformed pose message dropped: {err}")
            return
        self._publish(self.core.on_pose(data))

    def _on_timer(self, _event: Any) -> None:
        self._publish(self.core.tick(float(self.rospy.get_time())))

    def _on_goals(self, msg: Any) -> None:
        """A goal-file YAML document replaces the goal set (NodeCore.on_goals logs and drops a
        bad one)."""
        self.core.on_goals(str(msg.data), source=self.rospy.resolve_name(self.config.goals_topic))

    def _on_map(self, msg: Any) -> None:
        try:
            data = MapIn(
                msg.data,
                *messages.map_info_of(msg),
                frame_id=str(msg.header.frame_id),
                t_s=_stamp_s(self.rospy, msg.header),
            )
        except (AttributeError, TypeError, ValueError) as err:
            self.rospy.logwarn(f"malformed map message dropped: {err}")
            return
        self.core.on_map(data)  # returns at once; the fields are computed elsewhere

    def _click(self, msg: Any, msgtype: str) -> None:
        try:
            frame_id, x_m, y_m = messages.point_of(msg, msgtype)
            data = ClickIn(
                t_s=_stamp_s(self.rospy, msg.header), x_m=x_m, y_m=y_m, frame_id=frame_id
            )
        except (AttributeError, TypeError, ValueError) as err:
            self.rospy.logwarn(f"malformed click message dropped: {err}")
            return
        self.core.on_click(data)

    def _on_point(self, msg: Any) -> None:
        self._click(msg, _POINT_TYPE)

    def _on_nav_goal(self, msg: Any) -> None:
        self._click(msg, _NAV_GOAL_TYPE)

    def _publish(self, out: BeliefOut | None) -> None:
        if out is None:
            return
        n = len(out.goal_names)
        if self.belief_pub is not None:
            belief = self._Float32MultiArray()
            belief.layout.dim = [self._Dim(label=out.layout_label, size=n, stride=n)]
            belief.layout.data_offset = 0
            belief.data = list(out.probabilities)
            self.belief_pub.publish(belief)
        if self.stamped_pub is not None:
            stamped = self._JointState()
            stamped.header.stamp = self.rospy.Time.from_sec(out.t_s)
            stamped.header.frame_id = self.config.map_frame
            stamped.name = list(out.goal_names)
            stamped.position = list(out.probabilities)
            self.stamped_pub.publish(stamped)
        if self.goal_pub is not None:
            self.goal_pub.publish(self._String(data=out.most_probable))
        if self.marker_pub is not None:
            self.marker_pub.publish(self._markers(out))

    def _markers(self, out: BeliefOut) -> Any:
        rospy, marker_t = self.rospy, self._Marker
        array = self._MarkerArray()
        now = rospy.Time.now()
        lifetime = rospy.Duration(self.config.marker_lifetime_s)
        for m in out.markers:
            marker = messages.fill_marker(marker_t(), m, self.config.map_frame)
            marker.header.stamp = now
            marker.lifetime = lifetime
            array.markers.append(marker)
        return array

    def close(self) -> None:
        """Stop the core's solver at once, delete the markers, stop the timer and topics."""
        self.core.close()
        if self.timer is not None:
            self.timer.shutdown()
        for sub in self.subs:
            sub.unregister()
        if self.marker_pub is not None:
            clear = self._MarkerArray()
            clear.markers.append(messages.delete_all_markers(self._Marker(), self.config.map_frame))
            try:
                self.marker_pub.publish(clear)
                # The publisher's queue is sent by another thread: give it a moment.
                time.sleep(0.2)
            except Exception as err:  # shutting down anyway
                self.rospy.logdebug(f"could not delete the markers: {err}")


def command_line_params(argv: Sequence[str]) -> list[str]:
    """Names of the private parameters given as ``_name:=value`` arguments (as rospy reads them).

    Examples
    --------
    >>> command_line_params(["boir-ros1", "_goals:=g.yaml", "__name:=x", "map:=/m", "_rate_hz:=4"])
    ['goals', 'rate_hz']
    """
    out = []
    for arg in argv:
        if arg.startswith("_") and not arg.startswith("__") and ":=" in arg:
            out.append(arg[1:].split(":=", 1)[0])
    return out


def _private_params(rospy: Any) -> dict[str, Any]:
    names = NodeConfig.parameter_names()
    out = {n: rospy.get_param("~" + n) for n in names if rospy.has_param("~" + n)}
    # Report misspelt parameters instead of silently ignoring them.
    try:
        prefix = rospy.get_name().rstrip("/") + "/"
        for name in rospy.get_param_names():
            if name.startswith(prefix):
                short = name[len(prefix) :].split("/")[0]
                if short not in names:
                    out[short] = rospy.get_param(name)
    except Exception as err:  # the master may not list names; not fatal
        rospy.logdebug(f"cannot list parameters: {err}")
    return out


def _delete_params(rospy: Any, names: Sequence[str]) -> None:
    """Delete private parameters (those given on the command line) from the server."""
    for name in names:
        try:
            if rospy.has_param("~" + name):
                rospy.delete_param("~" + name)
        except Exception as err:  # the master may be gone already
            rospy.logdebug(f"cannot delete parameter ~{name}: {err}")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the node until shutdown; returns the exit code (1 on bad parameters)."""
    try:
        import rospy
    except ImportError:
        sys.stderr.write(
            "boir-ros1: rospy is not installed; on Debian/Ubuntu: apt install python3-rospy "
            "python3-geometry-msgs python3-nav-msgs python3-std-msgs "
            "python3-visualization-msgs\n"
        )
        return 1
    args = list(sys.argv if argv is None else ["boir-ros1", *argv])
    import rosgraph

    if not rosgraph.is_master_online():
        sys.stderr.write(
            f"boir-ros1: no ROS master at {rosgraph.get_master_uri()}; start one first "
            "(roscore, or rosmaster --core)\n"
        )
        return 1
    rospy.init_node("boir", argv=args)
    from_cli = command_line_params(args[1:])
    # Command-line parameters belong to this run only: delete them at exit, so that a later
    # start does not inherit them (a typo would otherwise break every later start).
    try:
        params = _private_params(rospy)
        node_name = rospy.get_name()
        hint = "clear them with: " + " && ".join(
            f"rosparam delete {node_name.rstrip('/')}/{n}"
            for n in sorted(set(params))
            if n not in NodeConfig.parameter_names()
        )
        config = NodeConfig.from_params(params, unknown_hint=hint)
        node = Ros1Node(rospy, config)
    except BoirError as err:
        rospy.logfatal(f"boir: {' '.join(str(err).split())}")
        _delete_params(rospy, from_cli)
        rospy.signal_shutdown("bad parameters")
        return 1
    rospy.loginfo(node.describe())
    rospy.loginfo(
        "boir: "
        + describe_parameter_sources(
            config, command_line=from_cli, server=[n for n in params if n not in from_cli]
        )
    )

    def on_shutdown() -> None:
        node.close()
        _delete_params(rospy, from_cli)

    rospy.on_shutdown(on_shutdown)
    rospy.spin()
    return 0


if __name__ == "__main__":  # pragma: no cover - run by the ROS test in a subprocess
    sys.exit(main())
