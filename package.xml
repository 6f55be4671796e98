<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- boir as a ROS package, so that a checkout can sit in a catkin workspace (or anywhere on
     ROS_PACKAGE_PATH) and `roslaunch boir boir.launch` finds it. The Python package itself is
     installed with pip (see docs/ros.md); this file only describes it to ROS tools. -->
<package format="3">
  <name>boir</name>
  <version>0.1.0</version>
  <description>
    Bayesian Operator Intent Recognition (BOIR): a live node that infers which goal the
    operator of a teleoperated robot is heading for, from its pose, the map and clicks.
  </description>
  <maintainer email="boir@example.org">boir developers</maintainer>
  <license>MIT</license>

  <buildtool_depend condition="$ROS_VERSION == 1">catkin</buildtool_depend>

  <exec_depend condition="$ROS_VERSION == 1">rospy</exec_depend>
  <exec_depend condition="$ROS_VERSION == 1">roslaunch</exec_depend>
  <exec_depend condition="$ROS_VERSION == 2">rclpy</exec_depend>
  <exec_depend condition="$ROS_VERSION == 2">launch</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <export>
    <build_type condition="$ROS_VERSION == 1">catkin</build_type>
  </export>
</package>
