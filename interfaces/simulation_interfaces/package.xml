<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>simulation_interfaces</name>
  <version>1.5.1</version>
  <description>Copy of the simulation_interfaces types the Dexter suite serves
    (srv/GetSimulatorFeatures, srv/ResetSimulation, srv/GetSimulationState,
    srv/SetSimulationState, srv/StepSimulation, action/SimulateSteps and the messages Result,
    SimulationState and SimulatorFeatures), their definition files taken unchanged from the
    jazzy branch of github.com/ros-simulation/simulation_interfaces (1.5.1), so that their type
    hashes equal a real peer's. Built by the Dexter Makefile into a prefix that lacks
    simulation_interfaces (the PyPI wheels have none); never meant to shadow a real
    simulation_interfaces.</description>
  <maintainer email="maintainers@dexter-robotics.org">Dexter maintainers</maintainer>
  <license>Apache-2.0</license>
  <url type="repository">https://github.com/ros-simulation/simulation_interfaces</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
