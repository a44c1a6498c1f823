<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>playmates_msgs</name>
  <version>0.1.0</version>
  <description>
    Messages of playmates (Jimmy and Jenny): blobs, sound events, arm actions, interaction
    records, saliencies, the learner's model, predictions and decisions, turn-taking.
    Generated with rosidl from msg_defs/ at the repository root (msg/ links there), the same
    definitions the pure-pip runtime reads.
  </description>
  <maintainer email="maintainers@playmates.example.org">playmates maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>diagnostic_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
