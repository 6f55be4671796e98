"""``boir-ros2``: the live intent-recognition node for ROS 2 (rclpy), a thin binding over core.

The same node as :mod:`boir.ros.ros1`, for ROS 2: all logic is in
:class:`boir.ros.core.NodeCore` (tested without ROS); this file only converts messages and
wires topics, QoS, timers and the logger. **It is not tested**: rclpy cannot be installed on the
machines boir is tested on. Keep it thin.

Parameters are node parameters named as :class:`boir.ros.core.NodeConfig`'s fields. ROS 2
parameters cannot hold lists of mappings, so ``goals`` is a goal YAML file or an inline YAML
string::

    boir-ros2 --ros-args -p goals:=goals.yaml -p method:=BOIR-AIRM -p rate_hz:=4.0
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from boir.errors import BoirError
from boir.ros.core import BeliefOut, ClickIn, FunctionLog, MapIn, NodeConfig, NodeCore, PoseIn
from boir.ros.messages import map_info_of, pose_of

__all__ = ["RclpyLog", "main"]


class RclpyLog(FunctionLog):
    """The core's log lines, through the node's rclpy logger."""

    def __init__(self, logger: Any) -> None:
        super().__init__(logger.info, logger.warning, logger.error)


def _run(args: Sequence[str] | None) -> int:
    import rclpy
    from geometry_msgs.msg import PointStamped, PoseStamped, PoseWithCovarianceStamped
    from nav_msgs.msg import OccupancyGrid, Odometry
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float32MultiArray, MultiArrayDimension, String
    from visualization_msgs.msg import Marker, MarkerArray

    rclpy.init(args=list(args) if args is not None else None)
    node = Node(
        "boir",
        allow_undeclared_parameters=True,
        automatically_declare_parameters_from_overrides=True,
    )
    log = node.get_logger()
    try:
        params = {p.name: p.value for p in node.get_parameters_by_prefix("").values()}
        params.pop("use_sim_time", None)  # rclpy's own parameter
        config = NodeConfig.from_params(params)
        core = NodeCore(config, log=RclpyLog(log))
    except BoirError as err:
        log.fatal(f"boir: {' '.join(str(err).split())}")
        node.destroy_node()
        rclpy.shutdown()
        return 1

    def stamp_s(header: Any) -> float:
        if header.stamp.sec == 0 and header.stamp.nanosec == 0:
            return float(node.get_clock().now().nanoseconds) * 1e-9
        return float(header.stamp.sec) + float(header.stamp.nanosec) * 1e-9

    belief_pub = node.create_publisher(Float32MultiArray, config.belief_topic, 10)
    # Transient local, like a latched ROS 1 topic: late subscribers get the current goal.
    latched = QoSProfile(
        depth=1,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
        reliability=ReliabilityPolicy.RELIABLE,
    )
    goal_pub = node.create_publisher(String, config.goal_topic, latched)
    marker_pub = node.create_publisher(MarkerArray, config.marker_topic, 2)

    def publish(out: BeliefOut | None) -> None:
        if out is None:
            return
        n = len(out.goal_names)
        msg = Float32MultiArray()
        msg.layout.dim = [MultiArrayDimension(label=out.layout_label, size=n, stride=n)]
        msg.data = [float(p) for p in out.probabilities]
        belief_pub.publish(msg)
        goal_pub.publish(String(data=out.most_probable))
        array = MarkerArray()
        now = node.get_clock().now().to_msg()
        for m in out.markers:
            marker = Marker()
            marker.header.frame_id = config.map_frame
            marker.header.stamp = now
            marker.ns = "boir"
            marker.id = m.marker_id
            marker.type = Marker.SPHERE if m.kind == "sphere" else Marker.TEXT_VIEW_FACING
            marker.action = Marker.ADD
            marker.pose.position.x = m.x_m
            marker.pose.position.y = m.y_m
            marker.pose.position.z = m.z_m
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = marker.scale.z = m.scale_m
            marker.color.r, marker.color.g, marker.color.b, marker.color.a = m.rgba
            marker.text = m.text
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
        core.on_map(data)  # the fields are computed on the core's worker thread

    def on_click(msg: Any, point: Any) -> None:
        try:
            data = ClickIn(
                t_s=stamp_s(msg.header),
                x_m=float(point.x),
                y_m=float(point.y),
                frame_id=str(msg.header.frame_id),
            )
        except (AttributeError, TypeError, ValueError) as err:
            log.warning(f"malformed click message dropped: {err}")
            return
        core.on_click(data)

    pose_class = {
        "PoseWithCovarianceStamped": PoseWithCovarianceStamped,
        "PoseStamped": PoseStamped,
        "Odometry": Odometry,
    }[config.pose_type]
    node.create_subscription(pose_class, config.pose_topic, on_pose, 10)
    if config.map_file:
        from boir.io.mapfile import read_map

        core.set_grid(read_map(config.map_file))
    else:
        node.create_subscription(OccupancyGrid, config.map_topic, on_map, latched)
    if config.clicked_point_topic:
        node.create_subscription(
            PointStamped, config.clicked_point_topic, lambda m: on_click(m, m.point), 10
        )
    if config.nav_goal_topic:
        node.create_subscription(
            PoseStamped, config.nav_goal_topic, lambda m: on_click(m, m.pose.position), 10
        )
    if config.rate_hz > 0:
        node.create_timer(
            1.0 / config.rate_hz,
            lambda: publish(core.tick(float(node.get_clock().now().nanoseconds) * 1e-9)),
        )
    log.info(
        f"boir: {config.method} over goals {', '.join(g.name for g in config.goals)}; "
        f"pose {config.pose_topic} ({config.pose_type}); belief on {config.belief_topic}"
    )
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        core.close()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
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
