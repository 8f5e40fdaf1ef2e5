cmake_minimum_required(VERSION 3.16)
project(aquanav_tools)
find_package(catkin REQUIRED)
catkin_python_setup()
catkin_package()
catkin_install_python(PROGRAMS scripts/sim_runner scripts/plot_run
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
