"""ROS interop: live nodes for ROS 1 (rospy) and ROS 2 (rclpy) over one ROS-independent core.

* :mod:`boir.ros.node` — :class:`~boir.ros.node.NodeCore`, all node logic with plain data in
  and out (tested without ROS), over :mod:`boir.ros.records` (what goes in and out),
  :mod:`boir.ros.config` (the parameters) and :mod:`boir.ros.markers` (RViz markers);
* :mod:`boir.ros.messages` — ROS messages ⇄ plain data; :mod:`boir.ros.limits` — input limits;
* :mod:`boir.ros.fieldsolver` — what the node's helper process (:mod:`boir.helper`) runs: a
  map's path-length fields solved into a cache folder;
* :mod:`boir.ros.ros1` — the ``boir-ros1`` node, a thin rospy binding (tested against a real
  ROS master where Debian's ROS 1 packages are installed);
* :mod:`boir.ros.ros2` — the ``boir-ros2`` node, a thin rclpy binding (not tested: rclpy is not
  installable on the machines boir is tested on).

Importing this package imports neither rospy nor rclpy.
"""

from __future__ import annotations

__all__: list[str] = []
