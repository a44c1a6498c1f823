# ROS 2 parameter file (the `/**` wildcard matches the node in any namespace). Every name is one
# that blob_detector declares (tests/node/test_params_declared.py checks it): the detector's
# tunables and a colour template's limits, here a stricter green and a debug image.
/**:
  ros__parameters:
    debug_image: true
    merge_gap: 0.5
    green:
      area_min: 60
      saturation_min: 90
