# boir-ros1's private parameters, for
#   roslaunch boir boir.launch ros_params_file:=$(rospack find boir)/launch/boir.ros1.yaml
# or `rosparam load launch/boir.ros1.yaml /boir && boir-ros1`.
# The goals of the authors' lab (scenario 1), in the map frame, metres.
goals: [{name: a, x: 24.44, y: 12.73}, {name: b, x: 29.08, y: 12.85}, {name: c, x: 33.76, y: 12.60}]
method: BOIR-AIRM
rate_hz: 4.0
click_radius_m: 4.0
