<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.1.0</version>
  <description>Copy of the one tf2_msgs interface the Dexter suite uses (msg/TFMessage), with the
    package, type and field names of ROS 2 Jazzy's tf2_msgs (0.36.x) so that its type hash equals a real
    peer's. Built by the Dexter Makefile into a prefix that lacks tf2_msgs (the PyPI wheels
    have none); never meant to shadow a real tf2_msgs.</description>
  <maintainer email="maintainers@dexter-robotics.org">Dexter maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
