<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>roadheader_twin</name>
  <version>0.1.0</version>
  <description>Digital twin of the XTR260 roadheader cutting-head rotor (Zhang et al., Actuators 2022):
    chi-square random pick loads, 9-DOF lateral-torsional rotor with Hertz bearings, virtual accelerometers,
    ROS 2 topics, MCAP bags and comparison with LMS-style measurements.</description>
  <maintainer email="twin@roadheader.invalid">roadheader_twin developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>roadheader_twin_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
