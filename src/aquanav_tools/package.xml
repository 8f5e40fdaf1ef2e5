<?xml version="1.0"?>
<package format="2">
  <name>aquanav_tools</name>
  <version>0.1.0</version>
  <description>AquaNav Python tools: closed-loop simulation runner (scripts/sim), run monitor,
    bag plots (scripts/plot_run) and bag viewer.</description>
  <maintainer email="aquanav@example.org">AquaNav developers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- Dependencies by rosdep key (install them with rosdep install, from the paths of src/). On Debian 12,
       where ROS 1 comes from Debian's own packages, scripts/lib.sh (aquanav_install, list
       AQUANAV_DEBS) installs the Debian packages behind these keys instead. -->
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>aquanav_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
</package>
