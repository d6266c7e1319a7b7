<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>dsm_example_controller</name>
  <version>0.1.0</version>
  <description>Example of a user's node in the mission graph: a track speed-ratio controller written against plain rclpy, run in place of ratio_controller with `dsm run --without ratio_controller`.</description>
  <maintainer email="dsm@example.org">DSM simulator maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>dsm_interfaces</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
