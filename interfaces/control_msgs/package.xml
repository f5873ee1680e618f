<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>control_msgs</name>
  <version>0.1.0</version>
  <description>Copy of the control_msgs interfaces the Dexter suite serves
    (action/FollowJointTrajectory, msg/JointTolerance, msg/JointComponentTolerance), with the
    package, type and field names of ROS 2 Jazzy's control_msgs (5.x) so that their type hashes
    equal a real peer's. Built by the Dexter Makefile into a prefix that lacks control_msgs (the
    PyPI wheels have none); never meant to shadow a real control_msgs.</description>
  <maintainer email="maintainers@dexter-robotics.org">Dexter maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
