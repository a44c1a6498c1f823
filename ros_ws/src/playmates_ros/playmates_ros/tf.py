"""The core's frames (playmates.frames) as tf2_msgs/TFMessage and sensor_msgs/CameraInfo.

tf2_ros is not among the ROS wheels, so the broadcasters are plain publishers with tf2_ros'
QoS (playmates_ros.qos.TF, TF_STATIC): /tf_static carries every fixed transform of the
publisher in one latched message, as StaticTransformBroadcaster sends it.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import CameraInfo
from tf2_msgs.msg import TFMessage

from playmates.frames import CameraCalibration, Transform

__all__ = ["camera_info_message", "tf_message", "transform_message"]


def transform_message(transform: Transform, stamp: Any) -> TransformStamped:
    """One transform, stamped (``stamp`` is a builtin_interfaces/Time)."""
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = transform.parent
    msg.child_frame_id = transform.child
    t, q = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = (float(v) for v in transform.translation)
    q.x, q.y, q.z, q.w = (float(v) for v in transform.rotation)
    return msg


def tf_message(transforms: Iterable[Transform], stamp: Any) -> TFMessage:
    """A TFMessage of several transforms with one stamp."""
    return TFMessage(transforms=[transform_message(t, stamp) for t in transforms])


def camera_info_message(calibration: CameraCalibration, stamp: Any, frame_id: str) -> CameraInfo:
    """sensor_msgs/CameraInfo for the image with this stamp and frame."""
    msg = CameraInfo()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.width, msg.height = int(calibration.width), int(calibration.height)
    msg.distortion_model = calibration.distortion_model
    msg.d = [float(v) for v in calibration.d]
    msg.k = [float(v) for v in calibration.k]
    msg.r = [float(v) for v in calibration.r]
    msg.p = [float(v) for v in calibration.p]
    return msg
