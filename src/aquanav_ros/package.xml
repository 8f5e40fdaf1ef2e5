<?xml version="1.0"?>
<package format="2">
  <name>aquanav_ros</name>
  <version>0.1.0</version>
  <description>
    ROS 1 runtime of AquaNav (Xanthidis et al., ICRA 2020, section III-D, Fig. 2): planner,
    waypoint controller, primitive estimator and simulated swimmer nodelets around aquanav_core.
  </description>
  <maintainer email="aquanav@example.org">AquaNav developers</maintainer>
  <license>BSD-3-Clause</license>

  <!-- Dependencies by rosdep key (install them with rosdep install, from the paths of src/). On Debian 12,
       where ROS 1 comes from Debian's own packages, scripts/lib.sh (aquanav_install, list
       AQUANAV_DEBS) installs the Debian packages behind these keys instead. -->
  <buildtool_depend>catkin</buildtool_depend>
  <depend>aquanav_core</depend>
  <depend>aquanav_msgs</depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>diagnostic_updater</depend>
  <depend>mrpt2</depend>
  <depend>libpcl-all-dev</depend>
  <exec_depend>aquanav_tools</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>rospy</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelets.xml"/>
  </export>
</package>
