# One robot's hardware-facing nodes on simulated hardware (included twice by sim.launch.yaml):
# its servos behind the sim's pty, its blob and sound detectors, in the robot's namespace.
launch:
- arg: {name: robot, description: "the robot (hw/<robot>.yaml; the namespace)"}
- arg: {name: sim_dir, default: /tmp/playmates-sim, description: "where the sim links the servo ptys"}
- arg: {name: latency_ms, default: "25.0", description: "the servo ptys' reply latency to plan timeouts with"}
- push-ros-namespace: {namespace: "$(var robot)"}
- node:
    pkg: playmates_ros
    exec: dynamixel
    output: screen
    respawn: "true"
    respawn_delay: 1.0
    param:
    - {name: robot, value: "$(var robot)"}
    - {name: port, value: "$(var sim_dir)/$(var robot)/ttyDXL"}
    - {name: port_wait, value: 30.0}
    - {name: use_sim_time, value: true}
    - {name: latency_ms, value: "$(var latency_ms)"}
- node:
    pkg: playmates_ros
    exec: blob_detector
    output: screen
    respawn: "true"
    respawn_delay: 1.0
    param:
    - {name: use_sim_time, value: true}
- node:
    pkg: playmates_ros
    exec: sound_detector
    output: screen
    respawn: "true"
    respawn_delay: 1.0
    param:
    - {name: use_sim_time, value: true}
