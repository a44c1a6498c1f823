cmake_minimum_required(VERSION 3.8)
project(playmates_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

# The message packages that msg_defs/ uses (keep in step with the <depend>s of package.xml;
# tests/unit/test_packaging_msgs.py checks both against the .msg files).
set(PLAYMATES_MSGS_DEPENDENCIES builtin_interfaces diagnostic_msgs sensor_msgs std_msgs)
foreach(_dependency IN LISTS PLAYMATES_MSGS_DEPENDENCIES)
  find_package(${_dependency} REQUIRED)
endforeach()

# msg_defs/ at the repository root is the single source of the definitions (the pure-pip
# runtime reads it too). msg/ is a symlink to it, so rosidl sees the usual msg/<Name>.msg
# layout and installs share/playmates_msgs/msg/ as ROS 2 tools expect. Globbing keeps a
# new .msg file from needing an edit here; CONFIGURE_DEPENDS re-runs the glob on every build.
file(GLOB PLAYMATES_MSGS_FILES
  RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
  CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg")
if(NOT PLAYMATES_MSGS_FILES)
  message(FATAL_ERROR
    "playmates_msgs: no .msg files in ${CMAKE_CURRENT_SOURCE_DIR}/msg. It must be the "
    "symlink msg -> ../../../msg_defs of the playmates repository: build from a git clone of "
    "the whole repository (or a copy that keeps symlinks, e.g. 'cp -a'), not from a copy of "
    "this folder alone.")
endif()
list(SORT PLAYMATES_MSGS_FILES)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${PLAYMATES_MSGS_FILES}
  DEPENDENCIES ${PLAYMATES_MSGS_DEPENDENCIES}
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
