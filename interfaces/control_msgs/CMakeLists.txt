cmake_minimum_required(VERSION 3.18)
project(control_msgs)

# Wire-compatible copy of the control_msgs interfaces the suite serves (ROS 2 Jazzy,
# control_msgs 5.x) for a prefix without control_msgs. Built by `make setup` with plain CMake
# against the venv (see the Makefile and README).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(std_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JointComponentTolerance.msg"
  "msg/JointTolerance.msg"
  "action/FollowJointTrajectory.action"
  DEPENDENCIES action_msgs builtin_interfaces geometry_msgs std_msgs trajectory_msgs
)

include("${CMAKE_CURRENT_SOURCE_DIR}/../cmake/dexter_fix_imported_includes.cmake")
dexter_fix_imported_includes()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
