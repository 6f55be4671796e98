"""``boir-ros2``: the live intent-recognition node for ROS 2 (rclpy), a thin binding over core.

The same node as :mod:`boir.ros.ros1`, for ROS 2: all logic is in
:class:`boir.ros.node.NodeCore` (tested without ROS, including the parameter handling this node
uses: :meth:`boir.ros.config.NodeConfig.from_ros2_params` and
:meth:`~boir.ros.config.NodeConfig.runtime_change_rejection`); this file only converts messages
and wires topics, QoS, timers and the logger. **It is not run in CI**: rclpy cannot be
installed on the machines boir is tested on. Keep it thin.

Parameters are node parameters named as :class:`boir.ros.config.NodeConfig`'s fields. ROS 2
parameters cannot hold lists of mappings, so ``goals`` is a goal YAML file (or that list as a
YAML string); a ``--params-file`` holds them best (``launch/boir.ros2.yaml``)::

    boir-ros2 --ros-args -p goals:=goals.yaml -p method:=BOIR-AIRM -p rate_hz:=4.0
    boir-ros2 --ros-args --params-file launch/boir.ros2.yaml

Parameters rclpy declares itself (``use_sim_time``, ``start_type_description_service``, ...) are
left alone; setting one of boir's while the node runs is refused with the reason (they are read
at start-up). The nav-goal topic defaults to ``goal_pose`` (RViz2's *2D Goal Pose*). SIGINT and
SIGTERM end the node cleanly (exit status 0).
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Sequence
from functools import partial
from typing import Any

from boir.errors import BoirError
from boir.ros.config import NodeConfig, describe_parameter_sources, ros2_topic_name, topic_enabled
from boir.ros.messages import (
    CLICK_TYPES,
    MAP_TYPE,
    delete_all_markers,
    fill_marker,
    map_info_of,
    message_class,
    origin_of,
    point_of,
    pose_of,
)
from boir.ros.node import NodeCore
from boir.ros.records import BeliefOut, ClickIn, FunctionLog, MapIn, PoseIn, TransformLookup

__all__ = ["RclpyLog", "main"]


class RclpyLog(FunctionLog):
    """The core's log lines, through the node's rclpy logger."""

    def __init__(self, logger: Any) -> None:
        super().__init__(logger.info, logger.warning, logger.error)


def _tf_lookup(node: Any) -> TransformLookup | None:
    try:
        import tf2_ros
        from rclpy.time import Time
    except ImportError:
        node.get_logger().warning(
            "boir: tf2_ros is not available; poses and clicks not in the map frame are dropped"
        )
        return None
    buffer = tf2_ros.Buffer()
    listener = tf2_ros.TransformListener(buffer, node)

    def lookup(target: str, source: str, t_s: float) -> tuple[float, float, float] | None:
        _ = listener  # kept alive with the lookup
        try:
            try:
                found = buffer.lookup_transform(target, source, Time(nanoseconds=int(t_s * 1e9)))
            except tf2_ros.ExtrapolationException:
                found = buffer.lookup_transform(target, source, Time())  # the latest
        except tf2_ros.TransformException:
            return None
        return origin_of(found)

    return lookup


def _run(args: Sequence[str] | None) -> int:
    import rclpy
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.executors import ExternalShutdownException
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float32MultiArray, MultiArrayDimension, String
    from visualization_msgs.msg import Marker, MarkerArray

    # SIGINT and SIGTERM are ours: they end the spin below, after which the markers are
    # deleted and the node is destroyed while the context is still up (rclpy's own handlers
    # would shut the context down first, and SIGTERM would raise in spin).
    stopping = threading.Event()
    try:
        from rclpy.signals import SignalHandlerOptions

        rclpy.init(
            args=list(args) if args is not None else None,
            signal_handler_options=SignalHandlerOptions.NO,
        )
        own_signals = True
    except (ImportError, TypeError):  # an rclpy without the option: its handlers stay
        rclpy.init(args=list(args) if args is not None else None)
        own_signals = False
    if own_signals:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: stopping.set())
    node = Node(
        "boir",
        allow_undeclared_parameters=True,
        automatically_declare_parameters_from_overrides=True,
    )
    log = node.get_logger()
    try:
        params = {p.name: p.value for p in node.get_parameters_by_prefix("").values()}
        config = NodeConfig.from_ros2_params(params, node_name=node.get_fully_qualified_name())
        core = NodeCore(config, log=RclpyLog(log), transform=_tf_lookup(node))
    except BoirError as err:
        log.fatal(f"boir: {' '.join(str(err).split())}")
        node.destroy_node()
        rclpy.try_shutdown()
        return 1

    def on_set_parameters(changes: list[Any]) -> Any:
        reasons = [
            r
            for r in (config.runtime_change_rejection(p.name, p.value) for p in changes)
            if r is not None
        ]
        return SetParametersResult(successful=not reasons, reason="; ".join(reasons))

    node.add_on_set_parameters_callback(on_set_parameters)

    def stamp_s(header: Any) -> float:
        if header.stamp.sec == 0 and header.stamp.nanosec == 0:
            return float(node.get_clock().now().nanoseconds) * 1e-9
        return float(header.stamp.sec) + float(header.stamp.nanosec) * 1e-9

    def topic(name: str) -> str:
        return ros2_topic_name(name)

    # Transient local, like a latched ROS 1 topic: late subscribers get the current goal.
    latched = QoSProfile(
        depth=1,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
        reliability=ReliabilityPolicy.RELIABLE,
    )
    belief_pub = stamped_pub = goal_pub = marker_pub = None
    if topic_enabled(config.belief_topic):
        belief_pub = node.create_publisher(Float32MultiArray, topic(config.belief_topic), 10)
    if topic_enabled(config.belief_stamped_topic):
        stamped_pub = node.create_publisher(JointState, topic(config.belief_stamped_topic), 10)
    if topic_enabled(config.goal_topic):
        goal_pub = node.create_publisher(String, topic(config.goal_topic), latched)
    if topic_enabled(config.marker_topic):
        marker_pub = node.create_publisher(MarkerArray, topic(config.marker_topic), 2)
    lifetime_ns = int(config.marker_lifetime_s * 1e9)

    def publish(out: BeliefOut | None) -> None:
        if out is None:
            return
        n = len(out.goal_names)
        if belief_pub is not None:
            msg = Float32MultiArray()
            msg.layout.dim = [MultiArrayDimension(label=out.layout_label, size=n, stride=n)]
            msg.data = [float(p) for p in out.probabilities]
            belief_pub.publish(msg)
        if stamped_pub is not None:
            stamped = JointState()
            sec, nanosec = divmod(round(out.t_s * 1e9), 1_000_000_000)
            stamped.header.stamp.sec, stamped.header.stamp.nanosec = int(sec), int(nanosec)
            stamped.header.frame_id = config.map_frame
            stamped.name = list(out.goal_names)
            stamped.position = [float(p) for p in out.probabilities]
            stamped_pub.publish(stamped)
        if goal_pub is not None:
            goal_pub.publish(String(data=out.most_probable))
        if marker_pub is None:
            return
        array = MarkerArray()
        now = node.get_clock().now().to_msg()
        for m in out.markers:
            marker = fill_marker(Marker(), m, config.map_frame)
            marker.header.stamp = now
            marker.lifetime.sec = lifetime_ns // 1_000_000_000
            marker.lifetime.nanosec = lifetime_ns % 1_000_000_000
            array.markers.append(marker)
        marker_pub.publish(array)

    def on_pose(msg: Any) -> None:
        try:
            frame_id, x_m, y_m, yaw_rad = pose_of(msg, config.pose_type)
            data = PoseIn(
                t_s=stamp_s(msg.header), x_m=x_m, y_m=y_m, yaw_rad=yaw_rad, frame_id=frame_id
            )
        except (AttributeError, TypeError, ValueError) as err:
            log.warning(f"malformed pose message dropped: {err}")
            return
        publish(core.on_pose(data))

    def on_map(msg: Any) -> None:
        try:
            data = MapIn(
                msg.data,
                *map_info_of(msg),
                frame_id=str(msg.header.frame_id),
                t_s=stamp_s(msg.header),
            )
        except (AttributeError, TypeError, ValueError) as err:
            log.warning(f"malformed map message dropped: {err}")
            return
        core.on_map(data)  # the fields are computed elsewhere; this returns at once

    def on_click(msg: Any, msgtype: str) -> None:
        try:
            frame_id, x_m, y_m = point_of(msg, msgtype)
            data = ClickIn(t_s=stamp_s(msg.header), x_m=x_m, y_m=y_m, frame_id=frame_id)
        except (AttributeError, TypeError, ValueError) as err:
            log.warning(f"malformed click message dropped: {err}")
            return
        core.on_click(data)

    pose_class = message_class(config.pose_type)
    node.create_subscription(pose_class, config.pose_topic, on_pose, 10)
    try:
        if config.map_file:
            from boir.io.mapfile import read_map

            core.set_grid(read_map(config.map_file))
        else:
            node.create_subscription(message_class(MAP_TYPE), config.map_topic, on_map, latched)
    except BoirError as err:
        log.fatal(f"boir: {' '.join(str(err).split())}")
        core.close()
        node.destroy_node()
        rclpy.try_shutdown()
        return 1
    # RViz2's Publish Point and 2D Goal Pose clicks, as the message table names them.
    for click_topic, click_type in zip(
        (config.clicked_point_topic, config.nav_goal_topic), CLICK_TYPES, strict=True
    ):
        if topic_enabled(click_topic):
            node.create_subscription(
                message_class(click_type), click_topic, partial(on_click, msgtype=click_type), 10
            )
    if topic_enabled(config.goals_topic):
        # A goal-file YAML document replaces the goal set (latched: transient local).
        node.create_subscription(
            String,
            topic(config.goals_topic),
            lambda m: core.on_goals(str(m.data), source=topic(config.goals_topic)),
            latched,
        )
    if node.get_parameter("use_sim_time").value:
        from rosgraph_msgs.msg import Clock

        node.create_subscription(
            Clock,
            "/clock",
            lambda m: core.on_clock(float(m.clock.sec) + float(m.clock.nanosec) * 1e-9),
            1,
        )
    if config.rate_hz > 0:
        node.create_timer(
            1.0 / config.rate_hz,
            lambda: publish(core.tick(float(node.get_clock().now().nanoseconds) * 1e-9)),
        )
    log.info(
        f"boir: {config.describe_method()} over goals {', '.join(g.name for g in config.goals)}; "
        f"pose {config.pose_topic} ({config.pose_type}), map "
        f"{config.map_file or config.map_topic}, clicks "
        f"{', '.join(config.enabled_click_topics) or 'none'}"
    )
    given = [n for n in params if n in NodeConfig.parameter_names()]
    log.info(
        "boir: "
        + describe_parameter_sources(
            config,
            command_line=given,
            command_line_label="--ros-args (-p, --params-file)",
            server_label=None,
        )
    )
    try:
        while not stopping.is_set() and rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass  # SIGINT / SIGTERM through rclpy's own handlers: a normal end too
    finally:
        core.close()
        if marker_pub is not None and rclpy.ok():
            clear = MarkerArray()
            clear.markers.append(delete_all_markers(Marker(), config.map_frame))
            marker_pub.publish(clear)
            time.sleep(0.1)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the node until shutdown; returns the exit code (1 on bad parameters)."""
    try:
        import rclpy  # noqa: F401
    except ImportError:
        sys.stderr.write("boir-ros2: rclpy is not installed; source a ROS 2 installation first\n")
        return 1
    return _run(argv)


if __name__ == "__main__":  # pragma: no cover - needs a ROS 2 installation
    sys.exit(main())
