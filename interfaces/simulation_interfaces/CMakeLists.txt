cmake_minimum_required(VERSION 3.18)
project(simulation_interfaces)

# Wire-compatible copy of the simulation_interfaces types the suite serves (ROS 2 Jazzy,
# simulation_interfaces 1.5.1, the jazzy branch) for a prefix without simulation_interfaces.
# Built by `make setup` with plain CMake against the venv (see the Makefile and README).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(action_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Result.msg"
  "msg/SimulationState.msg"
  "msg/SimulatorFeatures.msg"
  "srv/GetSimulationState.srv"
  "srv/GetSimulatorFeatures.srv"
  "srv/ResetSimulation.srv"
  "srv/SetSimulationState.srv"
  "srv/StepSimulation.srv"
  "action/SimulateSteps.action"
  DEPENDENCIES action_msgs builtin_interfaces
)

include("${CMAKE_CURRENT_SOURCE_DIR}/../cmake/dexter_fix_imported_includes.cmake")
dexter_fix_imported_includes()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
