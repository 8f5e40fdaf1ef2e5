<?xml version="1.0"?>
<package format="2">
  <name>aquanav_core</name>
  <version>0.1.0</version>
  <description>
    ROS-free core of AquaNav: scene model and parser, FCL collision world with swept-volume
    signed distance, independent path validator, Trajopt-style SE(3) optimiser with iterative
    BiT-RRT correction (Xanthidis et al., ICRA 2020), OMPL baselines, convex-hull mapping,
    waypoint control law, primitive estimator and kinematic swimmer models.
  </description>
  <maintainer email="aquanav@example.org">AquaNav developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>libfcl-dev</depend>
  <depend>ompl</depend>
  <depend>libpcl-all-dev</depend>
  <depend>octomap</depend>
  <depend>mrpt2</depend>
  <depend>assimp</depend>
  <build_depend>nlohmann-json-dev</build_depend>
  <test_depend>gtest</test_depend>
</package>
