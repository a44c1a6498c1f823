# One real robot: webcam, microphone, servo bus and the exploring/learning nodes.
#   ros2 launch playmates_ros graph.launch.py graph:=robot robot:=jimmy partner:=jenny
#   playmates launch robot robot:=jimmy partner:=jenny
name: robot
description: one real robot (Jimmy or Jenny) on its own hardware
arguments:
  robot: {default: jimmy, description: this robot (hw/<robot>.yaml)}
  partner: {default: jenny, description: the other robot}
  role: {default: learner, choices: [learner, partner], description: "learner explores, partner demonstrates"}
  strategy: {default: stimulus-enhancement, description: "the learner's exploration strategy (Table 6)"}
  partner_behaviour: {default: goal-only, description: "the partner's demonstration policy"}
  environment: {default: "", description: "partner only: the setting the teacher knows"}
  first: {default: jimmy, description: the robot that takes the first turn}
  budget: {default: 8, description: interactions of this robot}
  batch: {default: 8, description: the learner trains after every this many interactions}
  seed: {default: 1, description: seed of the robot's choices}
  port: {default: /dev/ttyUSB0, description: the Dynamixel bus}
  camera: {default: "0", description: webcam device index or path}
  audio_device: {default: "", description: "microphone (sounddevice name or index; empty: default)"}
  fresh: {default: false, description: start a new session instead of resuming}
nodes:
  - namespace: ${robot}
    nodes:
      - executable: camera
        parameters:
          - {device: "'${camera}'"}   # quoted: a device index ("0") stays the string the node declares
      - executable: microphone
        parameters:
          - {device: "${audio_device}"}
      - executable: blob_detector
      - executable: sound_detector
      - executable: dynamixel
        parameters:
          - {robot: "${robot}", port: "${port}"}
      - executable: behaviour
        parameters:
          - {robot: "${robot}", role: "${role}", strategy: "${strategy}",
             partner_behaviour: "${partner_behaviour}", environment: "${environment}",
             partner: "${partner}", first: "${first}", budget: "${budget}", seed: "${seed}",
             fresh: "${fresh}"}
      - executable: partner_relay
        parameters:
          - {partner: "${partner}"}
      - executable: learner
        parameters:
          - {robot: "${robot}", batch: "${batch}"}
