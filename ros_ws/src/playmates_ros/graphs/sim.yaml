# Jimmy and Jenny on simulated hardware: the simulated-hardware bridge and, per robot, the
# whole graph of separate nodes. Jimmy (the learner) explores with a social strategy and
# watches Jenny (the partner), who demonstrates by a policy that knows the setting.
#   playmates launch sim strategy:=blind-mimicking setting:=act3-obj50 budget:=8
name: sim
description: two robots (learner and partner) and the simulated hardware
arguments:
  learner: {default: jimmy, description: the robot that learns}
  partner: {default: jenny, description: the robot that demonstrates}
  setting: {default: act50-obj50, description: "the world's setting (sim_bridge/worlds/; Sect. 6.2)"}
  strategy: {default: stimulus-enhancement, description: "the learner's exploration strategy (Table 6)"}
  partner_behaviour: {default: goal-only, description: "the partner's demonstration policy (Table 7, or goal-only as in Sect. 6.2)"}
  budget: {default: 8, description: interactions of each robot}
  batch: {default: 8, description: the learner trains after every this many interactions}
  seed: {default: 1, description: seed of the robots' choices}
  rtf: {default: 1, description: "real-time factor of the simulated hardware"}
  camera_size: {default: 320x240, description: rendered camera resolution}
  fps: {default: 5, description: camera frames per sim second (the behaviour needs few; each costs CPU)}
  latency_ms: {default: 25.0, description: "the servo ptys' reply latency to plan timeouts with: generous, a loaded machine answers late"}
  state_dir: {default: "/tmp/playmates-session/${setting}-${strategy}-${seed}", description: "where journals and session files live: the same arguments resume the same session"}
  fresh: {default: false, description: "true clears the session at every (re)start of a node; for a new session that survives a respawn, give a new state_dir instead"}
  sim_dir: {default: /tmp/playmates-sim, description: "where the sim links the servo ptys (<sim_dir>/<robot>/ttyDXL); one per graph running at once"}
  hand_over: {default: outcome, description: "when the turn passes on: outcome (the other robot sets off while this one drives home) or home"}
  sim_args: {default: "", description: extra arguments for playmates sim (e.g. faults)}
  hardware_container: {default: hardware, description: "the process (playmates_ros.container) a robot's dynamixel, blob_detector and sound_detector share: <robot>/hardware; empty: a process per node"}
  learning_container: {default: learning, description: "the process a robot's behaviour, partner_relay and learner share: <robot>/learning; empty: a process per node"}
nodes:
  - name: sim
    command: "playmates sim --setting ${setting} --robots ${learner} ${partner} --rtf ${rtf} --camera-size ${camera_size} --fps ${fps} --seed ${seed} --link-dir ${sim_dir} ${sim_args}"
  - for_each: {robot: "${learner} ${partner}"}
    namespace: ${robot}
    nodes:
      - executable: dynamixel
        parameters:
          - {robot: "${robot}", port: "${sim_dir}/${robot}/ttyDXL", port_wait: 30.0, use_sim_time: true,
             latency_ms: "${latency_ms}"}
        container: ${hardware_container}
        respawn: true
        respawn_delay: 1.0
      - executable: blob_detector
        parameters:
          - {use_sim_time: true}
        container: ${hardware_container}
        respawn: true
        respawn_delay: 1.0
      - executable: sound_detector
        parameters:
          - {use_sim_time: true}
        container: ${hardware_container}
        respawn: true
        respawn_delay: 1.0
  - namespace: ${learner}
    nodes:
      - executable: behaviour
        parameters:
          - {robot: "${learner}", role: learner, strategy: "${strategy}", partner: "${partner}",
             first: "${learner}", budget: "${budget}", seed: "${seed}", use_sim_time: true,
             hand_over: "${hand_over}",
             state_file: "${state_dir}/${learner}-behaviour.json", fresh: "${fresh}"}
        container: ${learning_container}
        respawn: true          # killed mid-session, it resumes from its session file
        respawn_delay: 1.0
      - executable: partner_relay
        parameters:
          - {partner: "${partner}", use_sim_time: true}
        container: ${learning_container}
        respawn: true
        respawn_delay: 1.0
      - executable: learner
        parameters:
          - {robot: "${learner}", batch: "${batch}", evaluate: true, use_sim_time: true,
             journal: "${state_dir}/${learner}-journal.jsonl", fresh: "${fresh}"}
        container: ${learning_container}
        respawn: true          # killed mid-session, it resumes from its journal
        respawn_delay: 1.0
  - namespace: ${partner}
    nodes:
      - executable: behaviour
        parameters:
          - {robot: "${partner}", role: partner, partner_behaviour: "${partner_behaviour}",
             environment: "${setting}", partner: "${learner}", first: "${learner}",
             budget: "${budget}", seed: "${seed}", use_sim_time: true, hand_over: "${hand_over}",
             state_file: "${state_dir}/${partner}-behaviour.json", fresh: "${fresh}"}
        container: ${learning_container}
        respawn: true
        respawn_delay: 1.0
      - executable: partner_relay
        parameters:
          - {partner: "${learner}", use_sim_time: true}
        container: ${learning_container}
        respawn: true
        respawn_delay: 1.0
      - executable: learner       # Jenny journals (and so acknowledges) her own interactions too
        parameters:
          - {robot: "${partner}", batch: "${batch}", evaluate: true, use_sim_time: true,
             journal: "${state_dir}/${partner}-journal.jsonl", fresh: "${fresh}"}
        container: ${learning_container}
        respawn: true
        respawn_delay: 1.0
