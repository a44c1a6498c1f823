# Jenny's hardware: one protocol-1.0 Dynamixel bus with 8 AX-12A joints (two arms, torso
# rotation, neck tilt) and 2 AX-12A wheels in wheel mode. Read by playmates.dynamixel.robot
# (validated at start-up: a wrong entry stops the node with an error naming it), by the
# dynamixel node and by the simulated world (arm geometry, wheel geometry, action values).
#
# Units: metres, radians, seconds. Joint angle q is the robot's convention (below); the servo
# sees  servo_angle = direction * q + offset  (radians from the servo's centre, position 512).
robot: jenny

bus:
  port: /dev/ttyUSB0          # or /dev/serial/by-id/usb-FTDI_...; the simulated pty path in sim
  baudrate: 1000000           # AX-12A factory default (register 4 = 1)
  latency_ms: 1               # FTDI latency timer, 1 ms with hw/99-playmates-dynamixel.rules
  retries: 2                  # per transaction; never more (a dead servo must not stall the bus)
  return_delay_us: 100        # written to every servo (factory default 500 us)
  status_return_level: 2      # 2: every instruction answers, so write errors are seen

servo_defaults:               # written to every joint servo at configure
  compliance_margin: 1
  compliance_slope: 32
  torque_limit: 0.85          # fraction of max torque
  punch: 32

# Joint angle conventions (robot frame: x forward, y left, z up):
#  shoulder_pitch 0 = arm hanging down, + = arm swings forward/up (pi/2: pointing forward);
#  shoulder_roll  0 = arm in the sagittal plane, + = arm swings in, toward the midline;
#  elbow          0 = straight, + = forearm flexes forward/up;
#  torso_yaw      + = counter-clockwise seen from above;  neck_tilt + = looks down (REP 103: + about the y axis).
joints:
  - {name: left_shoulder_pitch,  id: 1, direction: 1,  offset: 0.03, min: -0.6, max: 2.0}
  - {name: right_shoulder_pitch, id: 2, direction: -1, offset: 0.0,  min: -0.6, max: 2.0}
  - {name: left_shoulder_roll,   id: 3, direction: -1, offset: 0.0,  min: -0.8, max: 0.8}
  - {name: right_shoulder_roll,  id: 4, direction: 1,  offset: 0.0,  min: -0.8, max: 0.8}
  - {name: left_elbow,           id: 5, direction: 1,  offset: 0.0,  min: -0.2, max: 1.6}
  - {name: right_elbow,          id: 6, direction: -1, offset: 0.0,  min: -0.2, max: 1.6}
  - {name: torso_yaw,            id: 7, direction: 1,  offset: -0.02, min: -1.3, max: 1.3}
  - {name: neck_tilt,            id: 8, direction: 1,  offset: 0.05, min: -0.7, max: 0.7}

wheels:
  left_wheel:  {id: 9,  direction: 1}    # + servo output (CCW) drives this wheel forward
  right_wheel: {id: 10, direction: -1}   # mounted mirrored
  radius: 0.033               # m
  track: 0.17                 # m between the wheel contact points
  max_speed: 6.18             # wheel rad/s at 100 % output (AX-12A no-load 59 rpm at 12 V)
  cmd_vel_timeout: 0.5        # s without cmd_vel -> wheels stop

geometry:
  base_front: 0.09            # base centre to the front of the base, along x
  upper_arm: 0.068            # shoulder to elbow
  forearm: 0.092              # elbow to hand centre
  arms:
    left:  {shoulder: [0.02, 0.075, 0.21], pitch: left_shoulder_pitch,  roll: left_shoulder_roll,  elbow: left_elbow}
    right: {shoulder: [0.02, -0.075, 0.21], pitch: right_shoulder_pitch, roll: right_shoulder_roll, elbow: right_elbow}
  camera: {joint: neck_tilt, position: [0.03, 0.0, 0.30]}

poses:
  home: {left_shoulder_pitch: 0.0, right_shoulder_pitch: 0.0, left_shoulder_roll: 0.0,
         right_shoulder_roll: 0.0, left_elbow: 0.3, right_elbow: 0.3, torso_yaw: 0.0, neck_tilt: 0.3}

# Action parameter values and their nominal physical values (docs/architecture.md). The
# simulated world classifies what the servos did with bin edges halfway between these.
actions:
  distance: {close: 0.10, middle: 0.17, far: 0.24}   # object centre to base front, m
  pose_speed: 1.5             # rad/s for getting into and out of primitives
  tolerance: 0.05             # rad: a joint has arrived when this close and not moving
  poke:
    arm: right
    joint: right_shoulder_pitch             # the poking shoulder: it sweeps at the poke speed
                                            # (into ready and back home at most half of it)
    ready: {right_shoulder_pitch: -0.4, right_shoulder_roll: 0.15, right_elbow: 0.0}
    sweep: [-0.4, 1.4]                      # shoulder pitch from -> to, rad
    speed: {slow: 1.0, medium: 3.0, fast: 6.0}   # peak shoulder speed, rad/s
  grasp:
    open: {left_shoulder_pitch: 1.2, right_shoulder_pitch: 1.2, left_shoulder_roll: -0.5,
           right_shoulder_roll: -0.5, left_elbow: 0.0, right_elbow: 0.0}
    speed: 1.5                              # roll speed of the closing sweep, rad/s
    hold: 0.5                               # s at the end of the sweep before returning home
    width: {small: 0.04, medium: 0.09, large: 0.14}   # hand gap at the end of the sweep, m
  neck: {joint: neck_tilt, speed: 1.0}
  torso: {joint: torso_yaw, speed: 1.0}

faults:
  recovery: reenable          # reenable: torque back on after cooldown once the alarm cleared; stay_off
  cooldown: 2.0               # s after the alarm cleared
  max_recoveries: 3           # per servo; then it stays off (reported)
  unresponsive_after: 3       # consecutive failed transactions -> reported missing, skipped
  reprobe_interval: 2.0       # s between pings of a missing servo
  action_timeout_margin: 1.5  # s added to the expected duration of a move before it fails
