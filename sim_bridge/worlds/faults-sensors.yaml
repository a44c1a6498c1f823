# A fault file for `playmates sim --faults sim_bridge/worlds/faults-sensors.yaml`: a bit of
# everything on the sensors, spread over the first minute of sim time (docs/sim.md, "Faults").
faults:
  - {kind: dark_frames, robot: jimmy, at: 10.0, duration: 2.0}
  - {kind: drop_frames, robot: jenny, at: 15.0, duration: 10.0, probability: 0.3}
  - {kind: camera_freeze, robot: jimmy, at: 30.0, duration: 3.0}
  - {kind: audio_clipping, robot: jenny, at: 20.0, duration: 1.0, gain: 8.0}
  - {kind: noise_burst, robot: jimmy, at: 40.0, duration: 0.5, level: -12.0}
