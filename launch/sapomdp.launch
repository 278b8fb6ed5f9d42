<?xml version="1.0"?>
<!-- sapomdp shared autonomy: the node, teleop_twist_keyboard (in an xterm) and RViz.

     export ROS_PACKAGE_PATH=$PWD/launch:$ROS_PACKAGE_PATH   # this folder is the package
     roslaunch sapomdp sapomdp.launch true_goal:=lemon
     roslaunch sapomdp sapomdp.launch config:=clutter teleop:=true rviz:=true
     roslaunch sapomdp sapomdp.launch mode:=external pose_topic:=/arm/ee_pose

     teleop_twist_keyboard and RViz are optional (off by default: roslaunch would print a red
     "cannot launch node" line for each one that is not installed); teleop:=true rviz:=true
     start them (Debian/ROS packages ros-noetic-teleop-twist-keyboard, rviz, and xterm).

     Keys (teleop_twist_keyboard): i/, = ±x, J/L (shift) or j/l = ±y, t/b = ±z, k = stop. -->
<launch>
  <arg name="config" default="$(dirname)/../configs/paper.toml"
       doc="TOML configuration or a shipped scenario name (clutter, ...)"/>
  <arg name="set" default="" doc="config overrides, 'section.key=value' separated by ';'"/>
  <arg name="mode" default="sim" doc="sim | external"/>
  <arg name="backend" default="kinematic" doc="sim-mode arm: kinematic | robosuite"/>
  <arg name="input_topic" default="/cmd_vel" doc="operator geometry_msgs/Twist"/>
  <arg name="pose_topic" default="/sapomdp/ee_pose_in" doc="external mode: arm PoseStamped"/>
  <arg name="true_goal" default="" doc="object the operator wants (publishes ~cross_entropy)"/>
  <arg name="teleop" default="false" doc="start teleop_twist_keyboard (if installed)"/>
  <arg name="teleop_prefix" default="xterm -e" doc="terminal for the keyboard teleop"/>
  <arg name="rviz" default="false" doc="start RViz with launch/sapomdp.rviz (if installed)"/>

  <node pkg="sapomdp" type="sapomdp_ros" name="sapomdp" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="input_topic" value="$(arg input_topic)"/>
    <param name="pose_topic" value="$(arg pose_topic)"/>
    <param if="$(eval arg('set') != '')" name="set" value="$(arg set)"/>
    <param if="$(eval arg('true_goal') != '')" name="true_goal" value="$(arg true_goal)"/>
  </node>

  <node if="$(arg teleop)" pkg="teleop_twist_keyboard" type="teleop_twist_keyboard.py"
        name="teleop" output="screen" launch-prefix="$(arg teleop_prefix)">
    <remap from="cmd_vel" to="$(arg input_topic)"/>
    <param name="speed" value="0.5"/>
    <param name="turn" value="1.0"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(dirname)/sapomdp.rviz"/>
</launch>
