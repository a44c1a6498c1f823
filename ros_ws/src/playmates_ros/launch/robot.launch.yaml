# One real robot (Jimmy or Jenny) on its own hardware: webcam, microphone, servo bus and the
# exploring/learning nodes, as a standard ROS 2 launch YAML file (the same graph as
# graphs/robot.yaml):
#   ros2 launch playmates_ros robot.launch.yaml robot:=jimmy partner:=jenny
#   playmates launch robot.launch.yaml robot:=jimmy partner:=jenny
launch:
- arg: {name: robot, default: jimmy, description: "this robot (hw/<robot>.yaml)"}
- arg: {name: partner, default: jenny, description: the other robot}
- arg: {name: role, default: learner, choices: [{value: learner}, {value: partner}], description: "learner explores, partner demonstrates"}
- arg: {name: strategy, default: stimulus-enhancement, description: "the learner's exploration strategy (Table 6)"}
- arg: {name: partner_behaviour, default: goal-only, description: "the partner's demonstration policy"}
- arg: {name: environment, default: "", description: "partner only: the setting the teacher knows"}
- arg: {name: first, default: jimmy, description: the robot that takes the first turn}
- arg: {name: budget, default: "8", description: interactions of this robot}
- arg: {name: batch, default: "8", description: the learner trains after every this many interactions}
- arg: {name: seed, default: "1", description: "seed of the robot's choices"}
- arg: {name: port, default: /dev/ttyUSB0, description: the Dynamixel bus}
- arg: {name: camera, default: "0", description: webcam device index or path}
- arg: {name: audio_device, default: "", description: "microphone (sounddevice name or index; empty: default)"}
- arg: {name: fresh, default: "false", description: start a new session instead of resuming}
- push-ros-namespace: {namespace: "$(var robot)"}
- node:
    pkg: playmates_ros
    exec: camera
    output: screen
    on_exit: shutdown
    param:
    - {name: device, value: "$(var camera)", type: str}   # "0" is the string the node declares
- node:
    pkg: playmates_ros
    exec: microphone
    output: screen
    on_exit: shutdown
    param:
    - {name: device, value: "$(var audio_device)", type: str}
- node: {pkg: playmates_ros, exec: blob_detector, output: screen, on_exit: shutdown}
- node: {pkg: playmates_ros, exec: sound_detector, output: screen, on_exit: shutdown}
- node:
    pkg: playmates_ros
    exec: dynamixel
    output: screen
    on_exit: shutdown
    param:
    - {name: robot, value: "$(var robot)"}
    - {name: port, value: "$(var port)"}
- node:
    pkg: playmates_ros
    exec: behaviour
    output: screen
    on_exit: shutdown
    param:
    - {name: robot, value: "$(var robot)"}
    - {name: role, value: "$(var role)"}
    - {name: strategy, value: "$(var strategy)"}
    - {name: partner_behaviour, value: "$(var partner_behaviour)"}
    - {name: environment, value: "$(var environment)", type: str}
    - {name: partner, value: "$(var partner)"}
    - {name: first, value: "$(var first)"}
    - {name: budget, value: "$(var budget)"}
    - {name: seed, value: "$(var seed)"}
    - {name: fresh, value: "$(var fresh)"}
- node:
    pkg: playmates_ros
    exec: partner_relay
    output: screen
    on_exit: shutdown
    param:
    - {name: partner, value: "$(var partner)"}
- node:
    pkg: playmates_ros
    exec: learner
    output: screen
    on_exit: shutdown
    param:
    - {name: robot, value: "$(var robot)"}
    - {name: batch, value: "$(var batch)"}
