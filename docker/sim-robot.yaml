# One robot's nodes against the simulated hardware of docker/compose.yaml's `sim` service, in
# its own container (the entry point's sim-robot mode):
#   ros2 launch playmates_ros graph.launch.py graph:=/opt/playmates/docker/sim-robot.yaml \
#     robot:=jenny partner:=jimmy role:=partner environment:=act50-obj50
# Unlike graphs/robot.yaml there is no camera or microphone node (the sim container publishes
# <robot>/camera/image_raw and <robot>/audio), the servo bus is /dev/ttyUSB0 as bridged by the
# entry point, and every node follows /clock. graphs/sim.yaml is the same system in one graph.
name: sim-robot
description: one robot (Jimmy or Jenny) in a container, against the simulated hardware of another
arguments:
  robot: {default: jimmy, description: this robot (hw/<robot>.yaml)}
  partner: {default: jenny, description: the other robot}
  role: {default: learner, choices: [learner, partner], description: "learner explores, partner demonstrates"}
  strategy: {default: stimulus-enhancement, description: "the learner's exploration strategy (Table 6)"}
  partner_behaviour: {default: goal-only, description: "the partner's demonstration policy"}
  environment: {default: "", description: "partner only: the setting the teacher knows (the sim's --setting)"}
  first: {default: jimmy, description: the robot that takes the first turn}
  budget: {default: 8, description: interactions of this robot}
  batch: {default: 8, description: the learner trains after every this many interactions}
  seed: {default: 1, description: seed of the robot's choices}
  port: {default: /dev/ttyUSB0, description: the bridged Dynamixel bus}
  state_dir: {default: /var/lib/playmates, description: where the journal and the session file live}
  fresh: {default: true, description: "start a new session (false resumes the one in state_dir)"}
nodes:
  - namespace: ${robot}
    nodes:
      - executable: dynamixel
        parameters:
          - {robot: "${robot}", port: "${port}", use_sim_time: true}
        respawn: true
        respawn_delay: 1.0
        respawn_max_retries: 5
      - executable: blob_detector
        parameters:
          - {use_sim_time: true}
      - executable: sound_detector
        parameters:
          - {use_sim_time: true}
      - executable: behaviour
        parameters:
          - {robot: "${robot}", role: "${role}", strategy: "${strategy}",
             partner_behaviour: "${partner_behaviour}", environment: "${environment}",
             partner: "${partner}", first: "${first}", budget: "${budget}", seed: "${seed}",
             use_sim_time: true, state_file: "${state_dir}/${robot}-behaviour.json", fresh: "${fresh}"}
        respawn: true          # killed mid-session, it resumes from its session file
        respawn_delay: 1.0
      - executable: partner_relay
        parameters:
          - {partner: "${partner}", use_sim_time: true}
      - executable: learner
        parameters:
          - {robot: "${robot}", batch: "${batch}", evaluate: true, use_sim_time: true,
             journal: "${state_dir}/${robot}-journal.jsonl", fresh: "${fresh}"}
        respawn: true          # killed mid-session, it resumes from its journal
        respawn_delay: 1.0
