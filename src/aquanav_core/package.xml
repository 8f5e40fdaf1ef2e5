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

  <!-- Dependencies by rosdep key (install them with rosdep install, from the paths of src/). On Debian 12,
       where ROS 1 comes from Debian's own packages, scripts/lib.sh (aquanav_install, list
       AQUANAV_DEBS) installs the Debian packages behind these keys instead. -->
  <buildtool_depend>catkin</buildtool_depend>
  <depend>eigen</depend>
  <depend>yaml-cpp</depend>
  <depend>libfcl-dev</depend>
  <depend>ompl</depend>
  <depend>libpcl-all-dev</depend>
  <depend>octomap</depend>
  <depend>mrpt2</depend>
  <depend>assimp</depend>
  <!-- Convex hulls of swept bodies and map blocks (libqhull_r; Debian/Ubuntu libqhull-dev). -->
  <depend>libqhull</depend>
  <!-- ProxSuite's header-only ProxQP (QP solver of the optimiser for large QPs and as fallback).
       rosdep key where a distro ships it (ROS Noetic: ros-noetic-proxsuite); on Debian 12, which
       has no package, scripts/lib.sh (aquanav_install) unpacks the headers of the PyPI wheel
       proxsuite==0.8.0 into .deps/proxsuite and CMakeLists.txt puts it on CMAKE_PREFIX_PATH.
       Its CMake config also needs cereal. -->
  <build_depend>proxsuite</build_depend>
  <!-- cereal (header-only serialisation), which ProxSuite's CMake config finds; rosdep key and
       Debian/Ubuntu package libcereal-dev. -->
  <build_depend>libcereal-dev</build_depend>
  <!-- DAQP 0.11.0 (dual active-set QP solver, MIT), the optimiser's default QP solver: no
       rosdep key and no distro package; scripts/lib.sh fetches its C sources from PyPI, checks
       their SHA-256 and puts them into .deps/daqp, and CMakeLists.txt compiles them. -->
  <build_depend>nlohmann-json-dev</build_depend>
  <test_depend>gtest</test_depend>
</package>
