# Only for catkin workspaces (ROS 1): boir is a Python package installed with pip; this makes
# `catkin_make` / `catkin build` accept the checkout and install the node script and launch files.
cmake_minimum_required(VERSION 3.10)
project(boir)
find_package(catkin REQUIRED)
catkin_package()
catkin_install_python(PROGRAMS scripts/boir_ros1
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
