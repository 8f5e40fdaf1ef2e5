<?xml version="1.0"?>
<package format="2">
  <name>aquanav_msgs</name>
  <version>0.1.0</version>
  <description>AquaNav messages: autopilot Command &lt;v, h, d, o&gt;, PlanStatus, NavigateTo action.</description>
  <maintainer email="aquanav@example.org">AquaNav developers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- Dependencies by rosdep key (install them with rosdep install, from the paths of src/). On Debian 12,
       where ROS 1 comes from Debian's own packages, scripts/lib.sh (aquanav_install, list
       AQUANAV_DEBS) installs the Debian packages behind these keys instead. -->
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
