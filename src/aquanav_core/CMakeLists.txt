cmake_minimum_required(VERSION 3.16)
project(aquanav_core LANGUAGES C CXX)

# ROS-free core library. catkin is used only to export the libraries and to register gtests;
# nothing here includes roscpp.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(AQUANAV_WERROR "Treat warnings in project code as errors" OFF)
set(AQUANAV_WARNINGS -Wall -Wextra -Wno-unused-parameter)
if(AQUANAV_WERROR)
  list(APPEND AQUANAV_WARNINGS -Werror)
endif()

# QP solver: ProxSuite's ProxQP (header-only), installed by aquanav_install (scripts/lib.sh) into .deps/proxsuite.
set(AQUANAV_DEPS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../.deps" CACHE PATH "Vendored-by-install deps")
list(APPEND CMAKE_PREFIX_PATH "${AQUANAV_DEPS_DIR}/proxsuite/cmeel.prefix")

find_package(catkin REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
find_package(proxsuite REQUIRED COMPONENTS proxsuite)
# Debian bookworm VTK 9.1 exports VTK::mpi linking MPI::MPI_C: find MPI first (harmless elsewhere).
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search filters features surface segmentation)
find_package(octomap REQUIRED)
find_package(mrpt-poses REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # JSON lines of aquanav_plan (Debian nlohmann-json3-dev)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES aquanav_scene aquanav_collision aquanav_planning aquanav_mapping aquanav_control
            aquanav_estimation aquanav_sim aquanav_navigation aquanav_closed_loop
  DEPENDS EIGEN3
)

include_directories(include)
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS})

function(aquanav_library name)
  add_library(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${AQUANAV_WARNINGS})
  target_include_directories(${name} PUBLIC include)
endfunction()

# ---------------------------------------------------------------- scene: model, parser, mesh/cloud IO
aquanav_library(aquanav_scene
  src/common/log.cpp
  src/common/param_table.cpp
  src/scene/scene.cpp
  src/scene/rotation.cpp
  src/scene/mesh_io.cpp
  src/scene/cloud_io.cpp
)
target_include_directories(aquanav_scene SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${ASSIMP_INCLUDE_DIRS})
target_link_libraries(aquanav_scene PRIVATE yaml-cpp ${ASSIMP_LIBRARIES} ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES})

# ---------------------------------------------------------------- collision: FCL world, validator
aquanav_library(aquanav_collision
  src/collision/collision_world.cpp
  src/collision/check_query.cpp
  src/collision/path_validator.cpp
)
target_link_libraries(aquanav_collision PUBLIC aquanav_scene PRIVATE fcl qhull_r)

# ---------------------------------------------------------------- QP solver: DAQP (C sources)
# DAQP's C sources, fetched by aquanav_install (scripts/lib.sh) into .deps/daqp; built here as a
# static library with its own flags (third-party code: no project warnings).
set(AQUANAV_DAQP_DIR "${AQUANAV_DEPS_DIR}/daqp/csrc")
if(NOT EXISTS "${AQUANAV_DAQP_DIR}/src/api.c")
  message(FATAL_ERROR "DAQP sources not found in ${AQUANAV_DAQP_DIR}: run scripts/demo or scripts/test (they install it)")
endif()
file(GLOB AQUANAV_DAQP_SOURCES "${AQUANAV_DAQP_DIR}/src/*.c")
add_library(aquanav_daqp STATIC ${AQUANAV_DAQP_SOURCES})
target_include_directories(aquanav_daqp SYSTEM PUBLIC "${AQUANAV_DAQP_DIR}/include")
set_target_properties(aquanav_daqp PROPERTIES C_STANDARD 99 POSITION_INDEPENDENT_CODE ON)
target_compile_options(aquanav_daqp PRIVATE -O3 -w)
target_link_libraries(aquanav_daqp PRIVATE m)

# ---------------------------------------------------------------- planning: optimiser, corrector, OMPL
aquanav_library(aquanav_planning
  src/planning/planner_config.cpp
  src/planning/planner_factory.cpp
  src/planning/ompl_planners.cpp
  src/planning/trajectory_optimizer.cpp
  src/planning/daqp_qp.cpp
  src/planning/corrector.cpp
  src/planning/escape.cpp
  src/planning/mover_tracker.cpp
  src/planning/plan_query.cpp
)
target_include_directories(aquanav_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
# (aquanav_mapping: MoverTracker's water test asks the observed-free water, FreeSpaceSnapshot.)
target_link_libraries(aquanav_planning PUBLIC aquanav_collision PRIVATE ${OMPL_LIBRARIES} proxsuite::proxsuite aquanav_daqp
  aquanav_mapping)

# ---------------------------------------------------------------- mapping: octomap history, hull map
aquanav_library(aquanav_mapping
  src/mapping/convex_hull_map.cpp
  src/mapping/observation_history.cpp
  src/mapping/free_space_map.cpp
  src/mapping/online_map.cpp
)
target_include_directories(aquanav_mapping SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(aquanav_mapping PUBLIC aquanav_collision PRIVATE
  ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
  ${PCL_FEATURES_LIBRARIES} ${PCL_SURFACE_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} ${OCTOMAP_LIBRARIES})

# ---------------------------------------------------------------- control, estimation, sim models
aquanav_library(aquanav_control src/control/waypoint_controller.cpp)
target_link_libraries(aquanav_control PUBLIC aquanav_collision)
aquanav_library(aquanav_estimation src/estimation/primitive_estimator.cpp)
target_link_libraries(aquanav_estimation PRIVATE mrpt::poses)
aquanav_library(aquanav_sim src/sim/swimmer_model.cpp src/sim/camera_model.cpp)
target_link_libraries(aquanav_sim PUBLIC aquanav_scene)

# The online policy (ROS-free; the planner nodelet and the campaign runner both use it).
aquanav_library(aquanav_navigation src/navigation/online_navigator.cpp)
target_link_libraries(aquanav_navigation PUBLIC aquanav_planning aquanav_mapping)

# The vehicle's whole online loop in one process (camera, map, policy, controller, swimmer).
aquanav_library(aquanav_closed_loop src/sim/closed_loop.cpp)
target_link_libraries(aquanav_closed_loop PUBLIC aquanav_navigation aquanav_sim aquanav_control)

# ---------------------------------------------------------------- command-line tools (no ROS)
add_executable(aquanav_plan apps/plan_main.cpp apps/cli_common.cpp)
target_compile_options(aquanav_plan PRIVATE ${AQUANAV_WARNINGS})
target_link_libraries(aquanav_plan aquanav_planning aquanav_mapping nlohmann_json::nlohmann_json yaml-cpp)
add_executable(aquanav_bench apps/bench_main.cpp apps/cli_common.cpp)
target_compile_options(aquanav_bench PRIVATE ${AQUANAV_WARNINGS})
target_include_directories(aquanav_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(aquanav_bench aquanav_planning aquanav_mapping ${OMPL_LIBRARIES}
  nlohmann_json::nlohmann_json yaml-cpp)
add_executable(aquanav_map_bench apps/map_bench_main.cpp)
target_compile_options(aquanav_map_bench PRIVATE ${AQUANAV_WARNINGS})
target_link_libraries(aquanav_map_bench aquanav_mapping aquanav_sim)
target_compile_definitions(aquanav_map_bench PRIVATE
  AQUANAV_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenes")
add_executable(aquanav_campaign apps/campaign_main.cpp apps/cli_common.cpp)
target_compile_options(aquanav_campaign PRIVATE ${AQUANAV_WARNINGS})
target_link_libraries(aquanav_campaign aquanav_closed_loop nlohmann_json::nlohmann_json yaml-cpp)
add_executable(aquanav_optimizer_growth apps/optimizer_growth_main.cpp)
target_compile_options(aquanav_optimizer_growth PRIVATE ${AQUANAV_WARNINGS})
target_link_libraries(aquanav_optimizer_growth aquanav_planning)
set_target_properties(aquanav_plan aquanav_bench aquanav_map_bench aquanav_optimizer_growth aquanav_campaign PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# ---------------------------------------------------------------- tests: one gtest file per class
if(CATKIN_ENABLE_TESTING)
  add_definitions(-DAQUANAV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                  -DAQUANAV_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../scenes")
  function(aquanav_gtest name)
    catkin_add_gtest(${name} test/${name}.cpp)
    target_compile_options(${name} PRIVATE ${AQUANAV_WARNINGS})
    target_link_libraries(${name} ${ARGN} gtest_main)
  endfunction()
  aquanav_gtest(test_scene aquanav_collision)
  aquanav_gtest(test_collision_world aquanav_collision)
  aquanav_gtest(test_path_validator aquanav_collision)
  aquanav_gtest(test_ompl_planners aquanav_planning)
  aquanav_gtest(test_trajectory_optimizer aquanav_planning)
  aquanav_gtest(test_daqp_qp aquanav_planning)
  aquanav_gtest(test_corrector aquanav_planning)
  aquanav_gtest(test_escape aquanav_planning)
  aquanav_gtest(test_mover_tracker aquanav_planning aquanav_mapping)
  aquanav_gtest(test_every_planner aquanav_planning)
  aquanav_gtest(test_bench_log aquanav_planning)
  add_dependencies(test_bench_log aquanav_bench)
  target_compile_definitions(test_bench_log PRIVATE
    AQUANAV_BENCH_BIN="$<TARGET_FILE:aquanav_bench>")
  aquanav_gtest(test_plan_cli nlohmann_json::nlohmann_json yaml-cpp)
  add_dependencies(test_plan_cli aquanav_plan aquanav_map_bench aquanav_campaign)
  target_compile_definitions(test_plan_cli PRIVATE AQUANAV_PLAN_BIN="$<TARGET_FILE:aquanav_plan>"
                             AQUANAV_MAP_BENCH_BIN="$<TARGET_FILE:aquanav_map_bench>"
                             AQUANAV_CAMPAIGN_BIN="$<TARGET_FILE:aquanav_campaign>")
  aquanav_gtest(test_camera_model aquanav_sim)
  aquanav_gtest(test_log aquanav_scene)
  aquanav_gtest(test_parameter_docs aquanav_navigation)
  add_dependencies(test_parameter_docs aquanav_plan)
  target_compile_definitions(test_parameter_docs PRIVATE AQUANAV_PLAN_BIN="$<TARGET_FILE:aquanav_plan>")
  aquanav_gtest(test_observation_history aquanav_mapping)
  aquanav_gtest(test_free_space_map aquanav_mapping)
  aquanav_gtest(test_online_navigator aquanav_navigation)
  aquanav_gtest(test_closed_loop aquanav_closed_loop)
  aquanav_gtest(test_convex_hull_map aquanav_mapping aquanav_sim)
  aquanav_gtest(test_waypoint_controller aquanav_control)
  aquanav_gtest(test_swimmer_model aquanav_sim aquanav_control)
  aquanav_gtest(test_primitive_estimator aquanav_estimation)
endif()

install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(TARGETS aquanav_scene aquanav_collision aquanav_planning aquanav_mapping aquanav_control
                aquanav_estimation aquanav_sim aquanav_navigation aquanav_closed_loop
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS aquanav_plan aquanav_bench aquanav_map_bench aquanav_campaign RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
