"""sensor_msgs/Image <-> numpy without ROS: the fields are read and written by name only.

Works with rclpy's message objects and the runtime's alike (anything with height, width,
encoding, is_bigendian, step and data), so the nodes stay thin and the conversion is tested
without DDS.
"""

from __future__ import annotations

import array
from typing import Any

import cv2
import numpy as np

from playmates.perception import PerceptionError

#: Encodings the detector accepts, with their channel count.
ENCODINGS = {"bgr8": 3, "rgb8": 3, "mono8": 1, "bgra8": 4, "rgba8": 4}


def image_to_bgr(msg: Any) -> np.ndarray:
    """A BGR8 (H, W, 3) array from an Image message (bgr8, rgb8, mono8, bgra8, rgba8)."""
    encoding = str(msg.encoding).lower()
    if encoding not in ENCODINGS:
        raise PerceptionError(f"image encoding {msg.encoding!r} is not supported; publish one of "
                              f"{', '.join(ENCODINGS)} (the camera node publishes bgr8)")
    channels = ENCODINGS[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    try:
        # numpy arrays (this runtime), array.array (rclpy) and bytes all expose a buffer.
        data = np.frombuffer(msg.data, np.uint8)
    except TypeError:
        data = np.asarray(msg.data, np.uint8)
    if height <= 0 or width <= 0 or step < width * channels or len(data) < step * height:
        raise PerceptionError(f"malformed image: {width}x{height} {encoding} step {step} with {len(data)} bytes of data")
    rows = data[: step * height].reshape(height, step)[:, : width * channels]
    img = rows.reshape(height, width, channels)
    if encoding == "bgr8":
        return img
    code = {"rgb8": cv2.COLOR_RGB2BGR, "mono8": cv2.COLOR_GRAY2BGR, "bgra8": cv2.COLOR_BGRA2BGR,
            "rgba8": cv2.COLOR_RGBA2BGR}[encoding]
    return cv2.cvtColor(np.ascontiguousarray(img), code)


def fill_image(msg: Any, image: np.ndarray) -> Any:
    """Fill an Image message from a BGR8 (H, W, 3) array; returns the message."""
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] != 3:
        raise PerceptionError(f"expected a BGR8 (H, W, 3) uint8 image, got {image.shape} {image.dtype}")
    image = np.ascontiguousarray(image)
    msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
    msg.encoding = "bgr8"
    msg.is_bigendian = 0
    msg.step = int(image.shape[1] * 3)
    # array.array is what rclpy's uint8[] setter takes without a per-element check (a numpy
    # array fails it there); the runtime takes it too.
    msg.data = array.array("B", image.tobytes())
    return msg
