# ROS 2 parameter file (the `/**` wildcard matches the node in any namespace).
/**:
  ros__parameters:
    publish_debug_image: false
    blur_kernel: 5
