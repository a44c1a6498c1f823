# The webcam on the neck of a Bioloid humanoid on wheels, as a pinhole camera.
#
# Frames (REP 103): the base frame has its origin on the floor under the centre of the wheeled
# base, x forward, y left, z up. The neck tilts about an axis parallel to y; a positive tilt
# looks DOWN (a positive rotation about +y turns +x towards -z). The camera looks along the
# neck's x axis. Blob bearings and distances (playmates_msgs/Blob) follow from a blob's image
# position, the neck tilt and these numbers (playmates.perception.camera).
camera:
  resolution: {width: 640, height: 480}
  # Intrinsics at that resolution (pixels); other resolutions are scaled from them. A typical
  # USB webcam: 60 degrees horizontal field of view.
  intrinsics: {fx: 554.3, fy: 554.3, cx: 319.5, cy: 239.5}
  # OpenCV distortion coefficients k1, k2, p1, p2, k3 (zeros: an ideal pinhole). The detector
  # undistorts blob positions with them; the simulated camera renders an ideal pinhole.
  distortion: [0.0, 0.0, 0.0, 0.0, 0.0]
  fps: 15
mounting:
  # The neck tilt axis in the base frame, metres.
  neck_axis: {x: 0.02, z: 0.30}
  # The camera's optical centre from the neck axis, in the neck frame (forward, up), metres.
  camera_offset: {forward: 0.035, up: 0.025}
  # The front edge of the base, x in the base frame: object distances (close / middle / far,
  # docs/architecture.md) are measured from it along the floor.
  base_front: 0.09            # = hw/<robot>.yaml geometry.base_front
neck:
  joint: neck_tilt          # the name in sensor_msgs/JointState
  default: 0.45             # rad, used when no joint_states arrive
  limits: [-0.35, 1.10]     # rad
