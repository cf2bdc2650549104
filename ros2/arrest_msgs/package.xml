<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>arrest_msgs</name>
  <version>1.0.0</version>
  <description>
    Messages of libarrest (RF-only robot following with a rotating directional antenna):
    Estimate (one tracker period) and Sweep (one RSSI sweep), as published by
    arrest-replay --ros2 on /arrest/estimate and /arrest/sweep.
  </description>
  <maintainer email="arrest@example.org">libarrest maintainers</maintainer>
  <license>MIT</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
