# Example graph: the simulated hardware plus a perception pair per robot.
# `playmates launch src/playmates/launch/examples/two_robots.yaml --dry-run robots:=jimmy`
name: two_robots
description: simulated hardware and, per robot, a camera and a blob detector
arguments:
  robots:
    default: jimmy jenny
    description: the robots to start nodes for (space- or comma-separated)
  use_sim_time:
    default: true
    description: follow /clock from the simulated hardware
    choices: [true, false]
  sim:
    default: true
    description: start the simulated hardware too
  green_area_min: 60
nodes:
  - name: sim
    command: "playmates sim --robots ${robots}"   # a string is split into words after substitution
    if: ${sim}
  - for_each: {robot: "${robots}"}
    namespace: ${robot}
    nodes:
      - executable: camera
        parameters:
          - {use_sim_time: "${use_sim_time}", frame_id: "${robot}/camera_optical_frame"}
      - executable: blob_detector
        parameters:
          - example_blob_detector.params.yaml
          - {use_sim_time: "${use_sim_time}", green: {area_min: "${green_area_min}"}}
        remappings:
          blobs/debug_image: debug/blobs
        required: false
        respawn: true
        respawn_delay: 2.0
