# Jimmy and Jenny on simulated hardware, as a standard ROS 2 launch YAML file: the simulated
# hardware and, per robot, the whole graph of separate nodes. Jimmy (the learner) explores with a
# social strategy and watches Jenny (the partner), who demonstrates by a policy that knows the
# setting. The same graph as graphs/sim.yaml; either launcher runs it:
#   playmates launch sim.launch.yaml strategy:=blind-mimicking setting:=act3-obj50 budget:=8
#   ros2 launch playmates_ros sim.launch.yaml strategy:=blind-mimicking
launch:
- arg: {name: learner, default: jimmy, description: the robot that learns}
- arg: {name: partner, default: jenny, description: the robot that demonstrates}
- arg: {name: setting, default: act50-obj50, description: "the world's setting (sim_bridge/worlds/; Sect. 6.2)"}
- arg: {name: strategy, default: stimulus-enhancement, description: "the learner's exploration strategy (Table 6)"}
- arg: {name: partner_behaviour, default: goal-only, description: "the partner's demonstration policy (Table 7, or goal-only as in Sect. 6.2)"}
- arg: {name: budget, default: "8", description: interactions of each robot}
- arg: {name: batch, default: "8", description: the learner trains after every this many interactions}
- arg: {name: seed, default: "1", description: "seed of the robots' choices"}
- arg: {name: rtf, default: "1", description: real-time factor of the simulated hardware}
- arg: {name: camera_size, default: 320x240, description: rendered camera resolution}
- arg: {name: fps, default: "5", description: "camera frames per sim second (the behaviour needs few; each costs CPU)"}
- arg: {name: latency_ms, default: "25.0", description: "the servo ptys' reply latency to plan timeouts with"}
- arg: {name: state_dir, default: "/tmp/playmates-session/$(var setting)-$(var strategy)-$(var seed)", description: "where journals and session files live: the same arguments resume the same session"}
- arg: {name: fresh, default: "false", description: "true clears the session at every (re)start of a node"}
- arg: {name: sim_dir, default: /tmp/playmates-sim, description: "where the sim links the servo ptys (<sim_dir>/<robot>/ttyDXL); one per graph running at once"}
- arg: {name: hand_over, default: outcome, description: "when the turn passes on: outcome or home"}
- arg: {name: sim_args, default: "", description: "extra arguments for playmates sim (e.g. faults)"}
- executable:
    name: sim
    cmd: "playmates sim --setting $(var setting) --robots $(var learner) $(var partner) --rtf $(var rtf) --camera-size $(var camera_size) --fps $(var fps) --seed $(var seed) --link-dir $(var sim_dir) $(var sim_args)"
    output: screen
    on_exit: shutdown
# The nodes both robots run (servos, perception): one include per robot.
- group:
    children:
    - include:
        file: "$(find-pkg-share playmates_ros)/launch/sim_robot.launch.yaml"
        arg:
        - {name: robot, value: "$(var learner)"}
        - {name: sim_dir, value: "$(var sim_dir)"}
        - {name: latency_ms, value: "$(var latency_ms)"}
- group:
    children:
    - include:
        file: "$(find-pkg-share playmates_ros)/launch/sim_robot.launch.yaml"
        arg:
        - {name: robot, value: "$(var partner)"}
        - {name: sim_dir, value: "$(var sim_dir)"}
        - {name: latency_ms, value: "$(var latency_ms)"}
# The learner: explores, journals, learns.
- group:
    children:
    - push-ros-namespace: {namespace: "$(var learner)"}
    - node:
        pkg: playmates_ros
        exec: behaviour
        output: screen
        respawn: "true"          # killed mid-session, it resumes from its session file
        respawn_delay: 1.0
        param:
        - {name: robot, value: "$(var learner)"}
        - {name: role, value: learner}
        - {name: strategy, value: "$(var strategy)"}
        - {name: partner, value: "$(var partner)"}
        - {name: first, value: "$(var learner)"}
        - {name: budget, value: "$(var budget)"}
        - {name: seed, value: "$(var seed)"}
        - {name: use_sim_time, value: true}
        - {name: hand_over, value: "$(var hand_over)"}
        - {name: state_file, value: "$(var state_dir)/$(var learner)-behaviour.json"}
        - {name: fresh, value: "$(var fresh)"}
    - node:
        pkg: playmates_ros
        exec: partner_relay
        output: screen
        respawn: "true"
        respawn_delay: 1.0
        param:
        - {name: partner, value: "$(var partner)"}
        - {name: use_sim_time, value: true}
    - node:
        pkg: playmates_ros
        exec: learner
        output: screen
        respawn: "true"          # killed mid-session, it resumes from its journal
        respawn_delay: 1.0
        param:
        - {name: robot, value: "$(var learner)"}
        - {name: batch, value: "$(var batch)"}
        - {name: evaluate, value: true}
        - {name: use_sim_time, value: true}
        - {name: journal, value: "$(var state_dir)/$(var learner)-journal.jsonl"}
        - {name: fresh, value: "$(var fresh)"}
# The partner: demonstrates by its policy; its learner journals (and so acknowledges) its own interactions.
- group:
    children:
    - push-ros-namespace: {namespace: "$(var partner)"}
    - node:
        pkg: playmates_ros
        exec: behaviour
        output: screen
        respawn: "true"
        respawn_delay: 1.0
        param:
        - {name: robot, value: "$(var partner)"}
        - {name: role, value: partner}
        - {name: partner_behaviour, value: "$(var partner_behaviour)"}
        - {name: environment, value: "$(var setting)"}
        - {name: partner, value: "$(var learner)"}
        - {name: first, value: "$(var learner)"}
        - {name: budget, value: "$(var budget)"}
        - {name: seed, value: "$(var seed)"}
        - {name: use_sim_time, value: true}
        - {name: hand_over, value: "$(var hand_over)"}
        - {name: state_file, value: "$(var state_dir)/$(var partner)-behaviour.json"}
        - {name: fresh, value: "$(var fresh)"}
    - node:
        pkg: playmates_ros
        exec: partner_relay
        output: screen
        respawn: "true"
        respawn_delay: 1.0
        param:
        - {name: partner, value: "$(var learner)"}
        - {name: use_sim_time, value: true}
    - node:
        pkg: playmates_ros
        exec: learner
        output: screen
        respawn: "true"
        respawn_delay: 1.0
        param:
        - {name: robot, value: "$(var partner)"}
        - {name: batch, value: "$(var batch)"}
        - {name: evaluate, value: true}
        - {name: use_sim_time, value: true}
        - {name: journal, value: "$(var state_dir)/$(var partner)-journal.jsonl"}
        - {name: fresh, value: "$(var fresh)"}
