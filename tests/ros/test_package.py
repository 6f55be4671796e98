"""The checkout as a ROS package: package.xml, the launch files and their example parameters.

That roslaunch really starts the node from ``launch/boir.launch`` is tested in
``tests/test_ros1_node.py``; here, without ROS, the files are checked to say what they must.
"""

from __future__ import annotations

import ast
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

import boir
from boir.ros.config import NodeConfig

ROOT = Path(__file__).resolve().parents[2]


def test_package_xml_is_format_3_and_names_boir_at_its_version() -> None:
    package = ET.parse(ROOT / "package.xml").getroot()
    assert package.tag == "package"
    assert package.get("format") == "3"
    assert package.findtext("name") == "boir"
    assert package.findtext("version") == boir.__version__
    assert package.findtext("license") == "MIT"
    depends = {d.text for d in package.iter("exec_depend")}
    for needed in ("geometry_msgs", "nav_msgs", "std_msgs", "sensor_msgs", "tf2_ros"):
        assert needed in depends
    conditions = {d.text: d.get("condition") for d in package.iter("exec_depend")}
    assert conditions["rospy"] == "$ROS_VERSION == 1"
    assert conditions["rclpy"] == "$ROS_VERSION == 2"


def test_ros1_launch_file_declares_its_arguments_and_runs_the_node_script() -> None:
    launch = ET.parse(ROOT / "launch" / "boir.launch").getroot()
    args = {a.get("name") for a in launch.iter("arg")}
    assert {"goals", "map", "method", "params_file"} <= args
    (node,) = launch.iter("node")
    assert (node.get("pkg"), node.get("type")) == ("boir", "boir_ros1")
    script = ROOT / "scripts" / "boir_ros1"
    assert script.stat().st_mode & 0o111, "the node script must be executable"
    assert "from boir.ros.ros1 import main" in script.read_text()
    params = {p.get("name") for p in node.iter("param")}
    assert params <= set(NodeConfig.parameter_names())
    # The params_file argument is the node's params_file (boir's parameter file, variants);
    # a rosparam YAML is loaded from ros_params_file.
    values = {p.get("name"): p.get("value") for p in node.iter("param")}
    assert values["params_file"] == "$(arg params_file)"
    (rosparam,) = node.iter("rosparam")
    assert rosparam.get("file") == "$(arg ros_params_file)"


def test_the_example_ros1_params_file_gives_a_valid_configuration() -> None:
    params = yaml.safe_load((ROOT / "launch" / "boir.ros1.yaml").read_text())
    config = NodeConfig.from_params(params)
    assert [g.name for g in config.goals] == ["a", "b", "c"]
    assert config.rate_hz == 4.0


def test_ros2_launch_file_is_python_that_runs_boir_ros2_with_a_params_file() -> None:
    source = (ROOT / "launch" / "boir.launch.py").read_text()
    tree = ast.parse(source)
    functions = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions
    assert '"boir-ros2"' in source
    assert '"--params-file"' in source
    declared = {
        n.args[0].value
        for n in ast.walk(tree)
        if isinstance(n, ast.Call)
        and getattr(n.func, "id", "") == "DeclareLaunchArgument"
        and isinstance(n.args[0], ast.Constant)
    }
    assert {"goals", "map", "method", "params_file", "ros_params_file", "namespace"} <= declared
    assert "f\"params_file:={arg('params_file')}\"" in source  # the node's parameter
