#!/bin/bash
# Entry point of the playmates image: set up ROS 2 and the workspace, then run one of
#   robot      one robot's graph on real hardware (ROBOT=jimmy|jenny; devices passed in)
#   sim-robot  one robot's graph against the simulated hardware of the `sim` service
#   sim        the simulated hardware of both robots, serving their servo buses over TCP
#   <command>  anything else, in the sourced environment (bash, ros2 topic list, playmates ...)
# Arguments after the mode are added to the ros2 launch / playmates sim command line.
# Sourcing this file only defines its functions (tests/unit/test_packaging_docker.py runs the
# servo bus bridge that way).
set -euo pipefail

die() {
  echo "playmates-entrypoint: error: $*" >&2
  exit 1
}

setup_environment() {
  # ROS's setup scripts read unset variables; source them with -u off.
  set +u
  # shellcheck source=/dev/null
  source "/opt/ros/${ROS_DISTRO}/setup.bash" --
  # shellcheck source=/dev/null
  source /opt/playmates/ros_ws/install/setup.bash --
  set -u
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

partner_of() {
  case "$1" in
    jimmy) echo jenny ;;
    jenny) echo jimmy ;;
    *) die "which robot is ${1}'s partner? set PARTNER" ;;
  esac
}

launch_graph() {
  # ros2 launch the graph GRAPH with the given name:=value arguments, then GRAPH_ARGUMENTS
  # (words, e.g. "role:=partner budget:=12"), then the container's own arguments.
  local graph="$1" extra
  shift
  read -r -a extra <<< "${GRAPH_ARGUMENTS:-}"
  exec ros2 launch playmates_ros graph.launch.py graph:="$graph" "$@" "${extra[@]}"
}

need_device() {
  # A missing device is the usual mistake: say which docker run option passes it in.
  local path="$1" option="$2" what="$3"
  [ -e "$path" ] || die "no ${what} at ${path}: pass it in with '${option}' (and see hw/ for the udev rules on the host)"
}

# The virtual servos live behind a pseudo-terminal in the sim container, which another
# container cannot open: socat carries the bytes over TCP, and on the robot side makes a pty at
# the usual device path, so the dynamixel node opens /dev/ttyUSB0 exactly as on the robot.
# "rawer", not socat's obsolete "raw": that one leaves a pty canonical, and servo replies would
# wait for a newline that never comes.

serve_servo_bus() {
  # Sim side, runs until killed: serve the bridge's pty LINK on tcp PORT.
  local link="$1" port="$2"
  # Listen only once the bridge has made the link: robots take an open port as "bus ready".
  until [ -e "$link" ]; do sleep 0.1; done
  # One connection at a time (max-children=1): two readers of one pty steal each other's
  # replies. A robot that reconnects (its container restarted) waits in the listen queue until
  # the previous connection has ended, instead of being accepted and then reset; -t 0.05 ends
  # a finished connection at once (socat's default lingers 0.5 s, and the robot's first
  # requests would time out meanwhile).
  while true; do
    socat -t 0.05 "TCP-LISTEN:${port},reuseaddr,fork,max-children=1,bind=${SIM_SERVO_BIND:-0.0.0.0}" \
      "FILE:${link},rawer,ignoreeof" || sleep 0.2
  done
}

attach_servo_bus() {
  # Robot side, runs until killed: a pty at DEVICE carrying the bus of HOST:PORT. socat opens
  # its addresses in order, so the pty appears only once the sim serves the bus: the node's
  # first requests are answered, not queued for a bus that is not there yet.
  local device="$1" host="$2" port="$3"
  echo "playmates-entrypoint: connecting ${device} to the simulated servo bus at ${host}:${port}" >&2
  # socat ends when the connection does (the sim restarted): connect and make the pty again.
  while true; do
    socat "TCP:${host}:${port},retry=3000,interval=0.2" "PTY,link=${device},rawer" || sleep 0.2
  done
}

main() {
  setup_environment
  local mode="${1:-robot}"
  [ $# -gt 0 ] && shift
  case "$mode" in
    robot)
      local robot
      robot="$(robot_name)"
      need_device "${SERVO_DEVICE:-/dev/ttyUSB0}" "--device ${SERVO_DEVICE:-/dev/ttyUSB0}" "Dynamixel servo bus"
      need_device "${CAMERA_DEVICE:-/dev/video0}" "--device ${CAMERA_DEVICE:-/dev/video0}" "webcam"
      need_device /dev/snd "--device /dev/snd --group-add audio" "sound device"
      echo "playmates-entrypoint: ${robot} on real hardware (RMW ${RMW_IMPLEMENTATION}, domain ${ROS_DOMAIN_ID:-0})"
      launch_graph "${GRAPH:-robot}" robot:="$robot" partner:="${PARTNER:-$(partner_of "$robot")}" "$@"
      ;;

    sim-robot)
      local robot host port device
      robot="$(robot_name)"
      host="${SIM_HOST:-sim}"
      port="$(servo_tcp_port "$robot")"
      device="${SERVO_DEVICE:-/dev/ttyUSB0}"
      attach_servo_bus "$device" "$host" "$port" &
      for _ in $(seq 1 1500); do [ -e "$device" ] && break; sleep 0.1; done
      need_device "$device" "the sim service (SIM_HOST=${host})" "simulated servo bus"
      echo "playmates-entrypoint: ${robot} on simulated hardware (servos ${device} <- ${host}:${port})"
      # docker/sim-robot.yaml: graphs/robot.yaml without camera and microphone (the sim
      # container publishes both), on sim time.
      launch_graph "${GRAPH:-${PLAYMATES_ROOT}/docker/sim-robot.yaml}" robot:="$robot" \
        partner:="${PARTNER:-$(partner_of "$robot")}" port:="$device" "$@"
      ;;

    sim)
      local robots links robot
      read -r -a robots <<< "${ROBOTS:-jimmy jenny}"
      links=/run/playmates
      for robot in "${robots[@]}"; do
        serve_servo_bus "${links}/${robot}/ttyDXL" "$(servo_tcp_port "$robot")" &
        echo "playmates-entrypoint: serving ${robot}'s simulated servo bus on tcp port $(servo_tcp_port "$robot")"
      done
      exec playmates sim --robots "${robots[@]}" --link-dir "$links" --setting "${SETTING:-act50-obj50}" "$@"
      ;;

    *)
      exec "$mode" "$@"
      ;;
  esac
}

# Run only when executed, not when sourced.
if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  main "$@"
fi
