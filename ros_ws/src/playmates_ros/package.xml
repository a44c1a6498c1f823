<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>playmates_ros</name>
  <version>0.1.0</version>
  <description>
    The ROS 2 nodes of playmates, one graph per robot (Jimmy, Jenny): camera, microphone,
    blob_detector, sound_detector, dynamixel, behaviour, partner_relay, learner. Thin wrappers
    around the ROS-free core library `playmates` (installed with pip from the repository root,
    see docs/packaging.md), with the graph descriptions, launch and parameter files.
  </description>
  <maintainer email="maintainers@playmates.example.org">playmates maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every import of the node package maps to one of these keys:
       tests/unit/test_packaging.py checks it. -->

  <!-- ROS 2 client library, parameter descriptors, launch. The middleware is Jazzy's default
       (rmw_fastrtps_cpp), which every ROS 2 installation has. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>

  <!-- Messages (imported as pkg.msg modules) -->
  <exec_depend>playmates_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>

  <!-- Third-party Python, for the nodes and the parts of the core they use -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-sklearn</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>dynamixel_sdk</exec_depend>
  <exec_depend>python3-sounddevice-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
