# A fault file for `playmates sim --faults sim_bridge/worlds/faults-servos.yaml`: the virtual
# servos' faults (docs/dynamixel.md says how the driver reports and recovers from each).
faults:
  - {kind: servo_lost_reply, robot: jimmy, servo: right_shoulder_pitch, at: 5.0, duration: 20.0, probability: 0.1}
  - {kind: servo_corrupt_checksum, robot: jenny, servo: left_elbow, at: 5.0, duration: 20.0, probability: 0.1}
  - {kind: servo_overload, robot: jimmy, servo: neck_tilt, at: 30.0, duration: 5.0}
  - {kind: servo_overheat, robot: jenny, servo: torso_yaw, at: 45.0}
