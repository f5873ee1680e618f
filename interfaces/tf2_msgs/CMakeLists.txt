cmake_minimum_required(VERSION 3.18)
project(tf2_msgs)

# Wire-compatible copy of tf2_msgs/msg/TFMessage (ROS 2 Jazzy) for a prefix without tf2_msgs.
# Built by `make setup` with plain CMake against the venv (see the Makefile and README).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

include("${CMAKE_CURRENT_SOURCE_DIR}/../cmake/dexter_fix_imported_includes.cmake")
dexter_fix_imported_includes()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
