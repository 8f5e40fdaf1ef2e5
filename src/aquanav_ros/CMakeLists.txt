cmake_minimum_required(VERSION 3.16)
project(aquanav_ros)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(AQUANAV_WERROR "Treat warnings in project code as errors" OFF)
set(AQUANAV_WARNINGS -Wall -Wextra -Wno-unused-parameter)
if(AQUANAV_WERROR)
  list(APPEND AQUANAV_WARNINGS -Werror)
endif()

set(CATKIN_DEPS roscpp nodelet pluginlib tf2 tf2_ros tf2_eigen tf2_geometry_msgs geometry_msgs
    nav_msgs sensor_msgs std_msgs visualization_msgs rosgraph_msgs actionlib actionlib_msgs
    dynamic_reconfigure diagnostic_updater aquanav_msgs aquanav_core)
find_package(catkin REQUIRED COMPONENTS ${CATKIN_DEPS})
find_package(Eigen3 REQUIRED)
find_package(mrpt-poses REQUIRED)
find_package(mrpt-ros1bridge REQUIRED)
# Map nodelet: voxel filter and hull markers.
find_package(PCL 1.10 REQUIRED COMPONENTS common filters surface)

generate_dynamic_reconfigure_options(cfg/PlannerReconfigure.cfg cfg/ControllerReconfigure.cfg)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES aquanav_ros_nodelets
  CATKIN_DEPENDS ${CATKIN_DEPS}
)

include_directories(include ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})

add_library(aquanav_ros_nodelets
  src/params.cpp
  src/planner_nodelet.cpp
  src/markers.cpp
  src/planner_reconfigure.cpp
  src/controller_nodelet.cpp
  src/swimmer_nodelet.cpp
  src/estimator_nodelet.cpp
  src/camera_nodelet.cpp
  src/map_nodelet.cpp
)
target_compile_options(aquanav_ros_nodelets PRIVATE ${AQUANAV_WARNINGS})
add_dependencies(aquanav_ros_nodelets ${PROJECT_NAME}_gencfg ${catkin_EXPORTED_TARGETS})
target_link_libraries(aquanav_ros_nodelets ${catkin_LIBRARIES} mrpt::poses mrpt::ros1bridge
  ${PCL_COMMON_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_SURFACE_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Full pipeline on every bundled known-map scene (scenes/*.yaml at the repository root).
  get_filename_component(AQUANAV_SCENES_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../scenes" REALPATH)
  file(GLOB AQUANAV_SCENES "${AQUANAV_SCENES_DIR}/*.yaml")
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test/known_map.test")
    set(AQUANAV_SCENES "")
  endif()
  foreach(scene ${AQUANAV_SCENES})
    get_filename_component(scene_name ${scene} NAME_WE)
    add_rostest(test/known_map.test ARGS scene:=${scene} scene_name:=${scene_name}
                DEPENDENCIES aquanav_ros_nodelets)
  endforeach()
  # Online navigation (camera + map + replanning): online scenes reached without contact
  # (ground truth), the diver avoided, bad clouds, the planner lost (the controller holds). online_diver runs at real time (a mover's
  # latency is simulated time), online_wreck at rate 3, online_cluttered at real time (with the
  # tests run side by side it touched the X-brace's late-seen upper arm: scripts/test runs them
  # one at a time).
  foreach(t online_pool online_bad_clouds online_wreck online_diver online_planner_lost
            online_cluttered)
    add_rostest(test/${t}.test DEPENDENCIES aquanav_ros_nodelets)
  endforeach()
  foreach(t odom_dropout goal_in_obstacle preempt estimator rviz_screenshot)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/test/${t}.test")
      add_rostest(test/${t}.test DEPENDENCIES aquanav_ros_nodelets)
    endif()
  endforeach()
endif()

install(TARGETS aquanav_ros_nodelets
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
