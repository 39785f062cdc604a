<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.0.0</version>
  <description>Stand-in for ROS 2's tf2_msgs on machines without a ROS install: only the
    TFMessage message, with the standard definition (so the same type hash). The package
    registry has no tf2_msgs wheel; scripts/setup.sh builds this into the venv when no
    tf2_msgs is installed there. Never built by colcon (COLCON_IGNORE): a ROS install has
    the real tf2_msgs.</description>
  <maintainer email="gearbox-sim@example.com">gearbox_sim_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
