cmake_minimum_required(VERSION 3.16)
project(aquanav_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs actionlib_msgs)

add_message_files(FILES Command.msg ControllerStatus.msg PlanStatus.msg Polytope.msg ConvexHullMap.msg)
add_action_files(FILES NavigateTo.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs actionlib_msgs)
