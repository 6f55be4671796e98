# boir-ros2's parameters, for `boir-ros2 --ros-args --params-file launch/boir.ros2.yaml`
# or `ros2 launch launch/boir.launch.py ros_params_file:=launch/boir.ros2.yaml`.
# ROS 2 parameters cannot hold lists of mappings: the goals are a goal file's path, or that
# list as one YAML string (as here).
boir:
  ros__parameters:
    goals: "[{name: a, x: 24.44, y: 12.73}, {name: b, x: 29.08, y: 12.85}, {name: c, x: 33.76, y: 12.60}]"
    method: BOIR-AIRM
    rate_hz: 4.0
    click_radius_m: 4.0
