<?xml version="1.0"?>
<!-- The boir node for ROS 1:
       roslaunch boir boir.launch goals:=/path/goals.yaml
       roslaunch boir boir.launch ros_params_file:=$(rospack find boir)/launch/boir.ros1.yaml
       roslaunch boir boir.launch goals:=/path/goals.yaml params_file:=/path/variants.yaml \
           method:=BOIR-sharp
     Give files as absolute paths: roslaunch starts the node in $ROS_HOME (~/.ros).
     Topics are relative: start it in a namespace (ROS_NAMESPACE=robot1, or <group ns=...>
     around an <include>) and it reads robot1/amcl_pose and publishes /robot1/boir/belief. -->
<launch>
  <!-- A goal YAML file (boir's goal files), or empty when ros_params_file holds the goals. -->
  <arg name="goals" default=""/>
  <!-- A map_server YAML file; empty: the node subscribes to the map topic. -->
  <arg name="map" default=""/>
  <!-- A recogniser (BOIR-AIRM, BOIR, RBII-1, ECF, ECF-geometric) or a variant of params_file;
       empty: the node's default (BOIR-AIRM) or ros_params_file's. -->
  <arg name="method" default=""/>
  <!-- boir's parameter file (the node's params_file: variants and methods' parameters, the
       YAML that `boir evaluate` reads with its params option); empty: none. -->
  <arg name="params_file" default=""/>
  <!-- A rosparam YAML file with any of the node's parameters (launch/boir.ros1.yaml). -->
  <arg name="ros_params_file" default=""/>
  <arg name="node_name" default="boir"/>
  <arg name="output" default="screen"/>

  <node pkg="boir" type="boir_ros1" name="$(arg node_name)" output="$(arg output)"
        required="false">
    <rosparam if="$(eval ros_params_file != '')" command="load" file="$(arg ros_params_file)"/>
    <param if="$(eval goals != '')" name="goals" value="$(arg goals)"/>
    <param if="$(eval map != '')" name="map_file" value="$(arg map)"/>
    <param if="$(eval method != '')" name="method" value="$(arg method)"/>
    <param if="$(eval params_file != '')" name="params_file" value="$(arg params_file)"/>
  </node>
</launch>
