"""The boir node for ROS 2 (``ros2 launch launch/boir.launch.py ros_params_file:=FILE``).

boir is installed with pip, not built by colcon, so this runs the ``boir-ros2`` console script
(on PATH) rather than a ``launch_ros`` Node of a package. Arguments: ``ros_params_file`` (a
ROS 2 parameters file, ``launch/boir.ros2.yaml``), ``goals`` (a goal file, overriding the ROS
parameters file), ``map`` (a map_server YAML), ``method`` (a method or a variant of
``params_file``) and ``params_file`` (boir's parameter file, the node's ``params_file``: the
file of ``boir evaluate --params``); ``namespace`` puts the node in a namespace.
Not run in CI (no ROS 2 there).
"""

from typing import Any

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction
from launch.substitutions import LaunchConfiguration


def _node(context: Any, *args: Any, **kwargs: Any) -> list[Any]:
    def arg(name: str) -> str:
        return str(LaunchConfiguration(name).perform(context))

    cmd = ["boir-ros2", "--ros-args", "-r", "__node:=boir"]
    if arg("namespace"):
        cmd += ["-r", f"__ns:=/{arg('namespace').strip('/')}"]
    if arg("ros_params_file"):
        cmd += ["--params-file", arg("ros_params_file")]
    if arg("goals"):
        cmd += ["-p", f"goals:={arg('goals')}"]
    if arg("map"):
        cmd += ["-p", f"map_file:={arg('map')}"]
    if arg("method"):
        cmd += ["-p", f"method:={arg('method')}"]
    if arg("params_file"):
        cmd += ["-p", f"params_file:={arg('params_file')}"]
    return [ExecuteProcess(cmd=cmd, output="screen", sigterm_timeout="5")]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            DeclareLaunchArgument("ros_params_file", default_value=""),
            DeclareLaunchArgument("params_file", default_value=""),
            DeclareLaunchArgument("goals", default_value=""),
            DeclareLaunchArgument("map", default_value=""),
            DeclareLaunchArgument("method", default_value=""),
            DeclareLaunchArgument("namespace", default_value=""),
            OpaqueFunction(function=_node),
        ]
    )
