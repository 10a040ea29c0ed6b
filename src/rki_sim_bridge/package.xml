<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rki_sim_bridge</name>
  <version>0.1.0</version>
  <description>Simulators standing in for the rki mobile robot and manipulator, the launcher that starts node sets from YAML, bag recorder and player, and data importers.</description>
  <maintainer email="rki@example.org">rki developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rki_msgs</exec_depend>
  <exec_depend>rki_manipulator</exec_depend>
  <exec_depend>rki_mobile</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- foxglove_bridge_node: the foxglove-sdk package from PyPI (pip; no rosdep key) -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
