"""``boir-ros1``: the live intent-recognition node for ROS 1 (rospy), a thin binding over core.

Subscribes to the robot pose, the map (latched ``/map``, or a map file) and operator clicks;
publishes the belief (``std_msgs/Float32MultiArray``, goal names in the layout label), the most
probable goal (``std_msgs/String``) and ``visualization_msgs/MarkerArray`` for RViz. Everything
it decides is decided by :class:`boir.ros.core.NodeCore`; this file only converts messages.

Parameters are private ROS parameters named as :class:`boir.ros.core.NodeConfig`'s fields::

    boir-ros1 _goals:=goals.yaml _method:=BOIR-AIRM _rate_hz:=4

or, in a launch file, ``<rosparam param="goals">[{name: a, x: 1.0, y: 2.0}, ...]</rosparam>``.
Run ``python -m boir.ros.ros1`` where the console script is not installed.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import fields
from typing import Any

from boir.errors import BoirError
from boir.ros.core import BeliefOut, ClickIn, FunctionLog, MapIn, NodeConfig, NodeCore, PoseIn
from boir.ros.messages import map_info_of, pose_of

__all__ = ["RospyLog", "main"]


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


class Ros1Node:
    """The rospy wiring of one :class:`NodeCore`."""

    def __init__(self, rospy: Any, config: NodeConfig) -> None:
        from geometry_msgs.msg import (
            PointStamped,
            PoseStamped,
            PoseWithCovarianceStamped,
        )
        from nav_msgs.msg import OccupancyGrid, Odometry
        from std_msgs.msg import Float32MultiArray, MultiArrayDimension, String
        from visualization_msgs.msg import Marker, MarkerArray

        self.rospy = rospy
        self.config = config
        self.core = NodeCore(config, log=RospyLog(rospy))
        self._Float32MultiArray = Float32MultiArray
        self._Dim = MultiArrayDimension
        self._String = String
        self._Marker = Marker
        self._MarkerArray = MarkerArray
        self.belief_pub = rospy.Publisher(config.belief_topic, Float32MultiArray, queue_size=10)
        self.goal_pub = rospy.Publisher(config.goal_topic, String, queue_size=10, latch=True)
        self.marker_pub = rospy.Publisher(config.marker_topic, MarkerArray, queue_size=2)
        pose_class = {
            "PoseWithCovarianceStamped": PoseWithCovarianceStamped,
            "PoseStamped": PoseStamped,
            "Odometry": Odometry,
        }[config.pose_type]
        self.subs = [rospy.Subscriber(config.pose_topic, pose_class, self._on_pose, queue_size=10)]
        if config.map_file:
            from boir.io.mapfile import read_map

            self.core.set_grid(read_map(config.map_file))
        else:
            # /map is latched by map_server: the subscription gets the last map at once.
            self.subs.append(
                rospy.Subscriber(config.map_topic, OccupancyGrid, self._on_map, queue_size=1)
            )
        if config.clicked_point_topic:
            self.subs.append(
                rospy.Subscriber(
                    config.clicked_point_topic, PointStamped, self._on_point, queue_size=10
                )
            )
        if config.nav_goal_topic:
            self.subs.append(
                rospy.Subscriber(
                    config.nav_goal_topic, PoseStamped, self._on_nav_goal, queue_size=10
                )
            )
        self.timer = None
        if config.rate_hz > 0:
            self.timer = rospy.Timer(rospy.Duration(1.0 / config.rate_hz), self._on_timer)

    # -- callbacks: message → plain data → core → message ------------------------------------
    def _on_pose(self, msg: Any) -> None:
        try:
            frame_id, x_m, y_m, yaw_rad = pose_of(msg, self.config.pose_type)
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

    def _on_map(self, msg: Any) -> None:
        try:
            data = MapIn(
                msg.data,
                *map_info_of(msg),
                frame_id=str(msg.header.frame_id),
                t_s=_stamp_s(self.rospy, msg.header),
            )
        except (AttributeError, TypeError, ValueError) as err:
            self.rospy.logwarn(f"malformed map message dropped: {err}")
            return
        self.core.on_map(data)  # returns at once; the fields are computed on a worker thread

    def _click(self, msg: Any, point: Any) -> None:
        try:
            data = ClickIn(
                t_s=_stamp_s(self.rospy, msg.header),
                x_m=float(point.x),
                y_m=float(point.y),
                frame_id=str(msg.header.frame_id),
            )
        except (AttributeError, TypeError, ValueError) as err:
            self.rospy.logwarn(f"malformed click message dropped: {err}")
            return
        self.core.on_click(data)

    def _on_point(self, msg: Any) -> None:
        self._click(msg, getattr(msg, "point", None))

    def _on_nav_goal(self, msg: Any) -> None:
        self._click(msg, getattr(getattr(msg, "pose", None), "position", None))

    def _publish(self, out: BeliefOut | None) -> None:
        if out is None:
            return
        n = len(out.goal_names)
        belief = self._Float32MultiArray()
        belief.layout.dim = [self._Dim(label=out.layout_label, size=n, stride=n)]
        belief.layout.data_offset = 0
        belief.data = list(out.probabilities)
        self.belief_pub.publish(belief)
        self.goal_pub.publish(self._String(data=out.most_probable))
        self.marker_pub.publish(self._markers(out))

    def _markers(self, out: BeliefOut) -> Any:
        rospy, marker_t = self.rospy, self._Marker
        array = self._MarkerArray()
        now = rospy.Time.now()
        for m in out.markers:
            marker = marker_t()
            marker.header.frame_id = self.config.map_frame
            marker.header.stamp = now
            marker.ns = "boir"
            marker.id = m.marker_id
            marker.type = marker_t.SPHERE if m.kind == "sphere" else marker_t.TEXT_VIEW_FACING
            marker.action = marker_t.ADD
            marker.pose.position.x = m.x_m
            marker.pose.position.y = m.y_m
            marker.pose.position.z = m.z_m
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = marker.scale.z = m.scale_m
            marker.color.r, marker.color.g, marker.color.b, marker.color.a = m.rgba
            marker.text = m.text
            array.markers.append(marker)
        return array

    def close(self) -> None:
        """Stop the timer, the subscriptions and the core's worker."""
        if self.timer is not None:
            self.timer.shutdown()
        for sub in self.subs:
            sub.unregister()
        self.core.close()


def _private_params(rospy: Any) -> dict[str, Any]:
    names = [f.name for f in fields(NodeConfig) if f.name != "extra"]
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
    rospy.init_node("boir", argv=args)
    try:
        config = NodeConfig.from_params(_private_params(rospy))
        node = Ros1Node(rospy, config)
    except BoirError as err:
        rospy.logfatal(f"boir: {' '.join(str(err).split())}")
        rospy.signal_shutdown("bad parameters")
        return 1
    rospy.loginfo(
        f"boir: {config.method} over goals {', '.join(g.name for g in config.goals)}; "
        f"pose {config.pose_topic} ({config.pose_type}), map "
        f"{config.map_file or config.map_topic}; belief on {config.belief_topic}"
    )
    rospy.on_shutdown(node.close)
    rospy.spin()
    return 0


if __name__ == "__main__":  # pragma: no cover - run by the ROS test in a subprocess
    sys.exit(main())
