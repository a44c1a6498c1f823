# Jimmy, Jenny and the simulated hardware, each in its own container, on ROS 2 Jazzy:
#
#   docker compose -f docker/compose.yaml up --build
#
# `sim` runs the world, the virtual servos, cameras and microphones of both robots and publishes
# /clock; `jimmy` (the learner) and `jenny` (the partner) each run one robot's graph
# (docker/sim-robot.yaml), their dynamixel node talking to the virtual servo bus over TCP
# (docker/entrypoint.sh). SETTING, STRATEGY, PARTNER_BEHAVIOUR and BUDGET choose the
# experiment, e.g.  STRATEGY=emulation docker compose -f docker/compose.yaml up
# One robot on real hardware instead:
#
#   ROBOT=jimmy docker compose -f docker/compose.yaml --profile hardware up robot
#
# docs/packaging.md has the details. DDS (Fast DDS, Jazzy's default) discovers over the compose
# network's multicast and talks UDP between containers (shared memory only inside one); set
# ROS_DOMAIN_ID to keep several stacks on one host apart.
name: playmates

x-image: &image
  image: playmates:jazzy
  build:
    context: ..
    dockerfile: docker/Dockerfile
  init: true
  # rclpy and ros2 launch stop cleanly on SIGINT (Ctrl-C), not on docker's default SIGTERM.
  stop_signal: SIGINT
  stop_grace_period: 20s

x-playmates: &playmates
  <<: *image
  networks: [playmates]

x-environment: &environment
  ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-0}

services:
  sim:
    <<: *playmates
    hostname: sim
    command: ["sim"]
    environment:
      <<: *environment
      ROBOTS: jimmy jenny
      SETTING: ${SETTING:-act50-obj50}

  jimmy:
    <<: *playmates
    hostname: jimmy
    command: ["sim-robot"]
    depends_on: [sim]
    environment:
      <<: *environment
      ROBOT: jimmy
      SIM_HOST: sim
      # Jimmy learns (graph arguments of docker/sim-robot.yaml).
      GRAPH_ARGUMENTS: role:=learner strategy:=${STRATEGY:-stimulus-enhancement} budget:=${BUDGET:-8}

  jenny:
    <<: *playmates
    hostname: jenny
    command: ["sim-robot"]
    depends_on: [sim]
    environment:
      <<: *environment
      ROBOT: jenny
      SIM_HOST: sim
      # Jenny demonstrates, knowing the sim's setting.
      GRAPH_ARGUMENTS: role:=partner partner_behaviour:=${PARTNER_BEHAVIOUR:-goal-only} environment:=${SETTING:-act50-obj50} budget:=${BUDGET:-8}

  # One robot on its own hardware (run it on that robot's computer).
  robot:
    <<: *image
    profiles: [hardware]
    command: ["robot"]
    # The partner robot is another computer: DDS must see the real network.
    network_mode: host
    devices:
      - ${SERVO_DEVICE:-/dev/ttyUSB0}:/dev/ttyUSB0
      - ${CAMERA_DEVICE:-/dev/video0}:/dev/video0
      - /dev/snd:/dev/snd
    environment:
      <<: *environment
      # The entry point stops with a clear error when it is not set.
      ROBOT: ${ROBOT:-}

networks:
  playmates: {}
