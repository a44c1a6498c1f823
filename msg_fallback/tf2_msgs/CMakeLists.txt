# tf2_msgs/msg/TFMessage alone, for environments without ROS 2's own tf2_msgs (it has no wheel
# on PyPI). scripts/build_interfaces.py builds it beside playmates_msgs only where the real
# package is missing; it lives outside ros_ws/src so that colcon on a robot never builds it over
# apt's ros-jazzy-tf2-msgs. The definition is the real one, so the type hash (and the wire type)
# is the standard one; tests/unit/test_frames.py checks the hash against rosbags' Jazzy store.
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
