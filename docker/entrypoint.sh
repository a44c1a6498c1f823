#!/bin/bash
# Entry point of the playmates image: set up ROS 2 and the workspace, then run one of
#   robot      one robot's graph on real hardware (ROBOT=jimmy|jenny; devices passed in)
#   sim-robot  one robot's graph against the simulated hardware of the `sim` service
#   sim        the simulated hardware of both robots, serving their servo buses over TCP
#   <command>  anything else, in the sourced environment (bash, ros2 topic list, playmates ...)
# Arguments after the mode are added to the ros2 launch / playmates sim command line.
set -euo pipefail

# ROS's setup scripts read unset variables; source them before turning -u back on.
set +u
# shellcheck source=/dev/null
source "/opt/ros/${ROS_DISTRO}/setup.bash" --
# shellcheck source=/dev/null
source /opt/playmates/ros_ws/install/setup.bash --
set -u

die() {
  echo "playmates-entrypoint: error: $*" >&2
  exit 1
}

robot_name() {
  local robot="${ROBOT:-}"
  [ -n "$robot" ] || die "set ROBOT to the robot this container drives (-e ROBOT=jimmy or -e ROBOT=jenny)"
  [ -f "${PLAYMATES_ROOT}/hw/${robot}.yaml" ] \
    || die "ROBOT=${robot} has no hardware description ${PLAYMATES_ROOT}/hw/${robot}.yaml (robots: jimmy, jenny)"
  echo "$robot"
}

# Servo bus ports, one per robot, on which the sim service serves the virtual buses.
servo_tcp_port() {
  case "$1" in
    jimmy) echo "${SIM_SERVO_PORT_JIMMY:-7101}" ;;
    jenny) echo "${SIM_SERVO_PORT_JENNY:-7102}" ;;
    *) die "no simulated servo bus port for robot '$1' (set SIM_SERVO_PORT_$(echo "$1" | tr '[:lower:]' '[:upper:]'))" ;;
  esac
}

need_device() {
  # A missing device is the usual mistake: say which docker run option passes it in.
  local path="$1" option="$2" what="$3"
  [ -e "$path" ] || die "no ${what} at ${path}: pass it in with '${option}' (and see hw/ for the udev rules on the host)"
}

mode="${1:-robot}"
[ $# -gt 0 ] && shift

case "$mode" in
  robot)
    robot="$(robot_name)"
    need_device "${SERVO_DEVICE:-/dev/ttyUSB0}" "--device ${SERVO_DEVICE:-/dev/ttyUSB0}" "Dynamixel servo bus"
    need_device "${CAMERA_DEVICE:-/dev/video0}" "--device ${CAMERA_DEVICE:-/dev/video0}" "webcam"
    need_device /dev/snd "--device /dev/snd --group-add audio" "sound device"
    echo "playmates-entrypoint: ${robot} on real hardware (RMW ${RMW_IMPLEMENTATION}, domain ${ROS_DOMAIN_ID:-0})"
    exec ros2 launch playmates_ros graph.launch.py graph:="${GRAPH:-robot}" robot:="$robot" "$@"
    ;;

  sim-robot)
    robot="$(robot_name)"
    host="${SIM_HOST:-sim}"
    port="$(servo_tcp_port "$robot")"
    device="${SERVO_DEVICE:-/dev/ttyUSB0}"
    # The virtual servos live behind a pseudo-terminal in the sim container, which another
    # container cannot open; socat makes a local pty at the usual device path and carries its
    # bytes over TCP, so the dynamixel node opens /dev/ttyUSB0 exactly as on the robot.
    # socat ends when the node closes the port (or the sim restarts): start it again.
    ( while true; do
        socat "PTY,link=${device},raw,echo=0" "TCP:${host}:${port},retry=60,interval=1" || sleep 1
      done ) &
    for _ in $(seq 1 50); do [ -e "$device" ] && break; sleep 0.1; done
    need_device "$device" "the sim service" "simulated servo bus"
    echo "playmates-entrypoint: ${robot} on simulated hardware (servos ${device} <- ${host}:${port})"
    # Graph arguments that swap the hardware drivers for the simulated ones (words, split here).
    read -r -a sim_arguments <<< "${SIM_GRAPH_ARGUMENTS:-sim:=true use_sim_time:=true}"
    exec ros2 launch playmates_ros graph.launch.py graph:="${GRAPH:-robot}" robot:="$robot" \
      "${sim_arguments[@]}" "$@"
    ;;

  sim)
    read -r -a robots <<< "${ROBOTS:-jimmy jenny}"
    links=/run/playmates
    for robot in "${robots[@]}"; do
      port="$(servo_tcp_port "$robot")"
      link="${links}/${robot}/ttyDXL"
      # The bridge makes one pty per robot behind ${link}; socat opens it for each connection
      # (fork), so a robot container that restarts finds its bus again.
      socat "TCP-LISTEN:${port},reuseaddr,fork" "FILE:${link},raw,echo=0,ignoreeof" &
      echo "playmates-entrypoint: serving ${robot}'s simulated servo bus ${link} on tcp port ${port}"
    done
    exec playmates sim --robots "${robots[@]}" --link-dir "$links" "$@"
    ;;

  *)
    exec "$mode" "$@"
    ;;
esac
