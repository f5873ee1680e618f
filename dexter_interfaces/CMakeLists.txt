cmake_minimum_required(VERSION 3.18)
project(dexter_interfaces)

# Works in two settings:
#  * colcon on a real ROS 2 Jazzy install (nothing special happens below);
#  * plain CMake against a Python venv that holds the ROS 2 Jazzy PyPI wheels:
#      cmake -S dexter_interfaces -B build/dexter_interfaces \
#        -DCMAKE_PREFIX_PATH=$PWD/.venv -DCMAKE_INSTALL_PREFIX=$PWD/.venv \
#        -DPython3_EXECUTABLE=$PWD/.venv/bin/python
#      cmake --build build/dexter_interfaces -j2 && cmake --install build/dexter_interfaces

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)
find_package(action_msgs REQUIRED)

# Every msg/*.msg, srv/*.srv and action/*.action file (re-globbed at build time when one is added or removed).
file(GLOB msg_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg")
file(GLOB srv_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/srv/*.srv")
file(GLOB action_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/action/*.action")
list(SORT msg_files)
list(SORT srv_files)
list(SORT action_files)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  ${action_files}
  DEPENDENCIES builtin_interfaces geometry_msgs trajectory_msgs action_msgs
)

# The wheels' imported targets carry include paths of the machine that built them; the fix is
# shared with the interface copies in interfaces/ (see the file for the details).
include("${CMAKE_CURRENT_SOURCE_DIR}/../interfaces/cmake/dexter_fix_imported_includes.cmake")
dexter_fix_imported_includes()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
