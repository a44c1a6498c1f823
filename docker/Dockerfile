# syntax=docker/dockerfile:1
#
# playmates on ROS 2 Jazzy: one robot's graph (Jimmy or Jenny) on real hardware, or the
# simulated hardware for both. The context is the repository root:
#
#   docker build -f docker/Dockerfile -t playmates:jazzy .
#   docker run --rm -it --network host --device /dev/ttyUSB0 --device /dev/video0 \
#     --device /dev/snd --group-add audio -e ROBOT=jimmy playmates:jazzy robot
#
# docs/packaging.md explains every step; docker/compose.yaml runs Jimmy, Jenny and the
# simulated hardware together. (No Docker engine exists on the machines this project is
# developed on: tests/unit/test_packaging_docker.py checks this file by reading it.)

FROM ros:jazzy

# PIP_BREAK_SYSTEM_PACKAGES: Ubuntu 24.04's Python is "externally managed" (PEP 668); rosdep's
# -pip keys and the core library are installed into it on purpose, next to ROS's own packages.
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_BREAK_SYSTEM_PACKAGES=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONUNBUFFERED=1 \
    PLAYMATES_ROOT=/opt/playmates \
    FASTRTPS_DEFAULT_PROFILES_FILE=/opt/playmates/src/playmates/launch/fastdds.xml

# What rosdep does not bring: pip (for rosdep's -pip keys and the core), PortAudio's library
# (sounddevice loads it at run time), socat (the simulated servo bus between containers), the
# core's plotting and progress-bar libraries and the live view's web server (its CLI). The
# middleware is Jazzy's default, Fast DDS (in the base image), the one the pip wheels of rclpy
# bring too; the profile above gives it a 16 MB shared-memory segment for camera images
# (docs/runtime.md).
# Versions are not pinned (hadolint DL3008), like the ros:jazzy image's own: they follow
# Ubuntu 24.04 and the Jazzy sync that the base image is built from.
# hadolint ignore=DL3008
RUN apt-get update && apt-get install -y --no-install-recommends \
      python3-pip \
      libportaudio2 \
      socat \
      python3-matplotlib \
      python3-tqdm \
      python3-aiohttp \
    && rm -rf /var/lib/apt/lists/*

WORKDIR /opt/playmates

# The manifests alone first, so the dependency layer is rebuilt only when they change.
COPY ros_ws/src/playmates_msgs/package.xml ros_ws/src/playmates_msgs/package.xml
COPY ros_ws/src/playmates_ros/package.xml ros_ws/src/playmates_ros/package.xml
RUN apt-get update \
    && rosdep update --rosdistro "$ROS_DISTRO" \
    && rosdep install --from-paths ros_ws/src --ignore-src --rosdistro "$ROS_DISTRO" -y \
    && rm -rf /var/lib/apt/lists/*

# The whole repository: msg_defs/ (ros_ws/src/playmates_msgs/msg links to it), hw/, the core.
COPY . /opt/playmates

# The core library (src/playmates) and the simulated hardware (sim_bridge/playmates_sim).
# Editable (-e): the core finds hw/ and sim_bridge/worlds/ next to its own source files.
# --no-deps: its dependencies came from apt through rosdep above. Letting pip resolve them
# would replace Ubuntu's numpy 1.26 with numpy 2 (opencv-python pulls it in), and ROS's
# compiled message support, built against Ubuntu's numpy, would stop importing. mcap has no
# apt package: pip, with numpy pinned to the installed one. pyproject's ros-jazzy-* wheels are
# the pip-only machines' rclpy; here ROS's own packages from apt are used.
RUN python3 -c 'import numpy; print(f"numpy=={numpy.__version__}")' > /tmp/system-numpy.txt \
    && python3 -m pip install --no-deps -e /opt/playmates \
    && python3 -m pip install -c /tmp/system-numpy.txt mcap \
    && rm /tmp/system-numpy.txt \
    && mkdir -p /var/lib/playmates

# The workspace: playmates_msgs (rosidl, from msg_defs/) and playmates_ros (the nodes).
WORKDIR /opt/playmates/ros_ws
RUN . "/opt/ros/$ROS_DISTRO/setup.sh" \
    && colcon build --cmake-args -DCMAKE_BUILD_TYPE=Release --event-handlers console_cohesion+ \
    && rm -rf build log
WORKDIR /opt/playmates

COPY docker/entrypoint.sh /usr/local/bin/playmates-entrypoint
RUN chmod 0755 /usr/local/bin/playmates-entrypoint

ENTRYPOINT ["/usr/local/bin/playmates-entrypoint"]
CMD ["robot"]
