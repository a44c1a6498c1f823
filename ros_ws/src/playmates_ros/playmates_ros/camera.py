"""camera: the webcam as sensor_msgs/Image (bgr8) on camera/image_raw, and its calibration.

Beside every image, camera/camera_info (sensor_msgs/CameraInfo, the same stamp and frame) holds
the camera model of hw/camera.yaml at the opened resolution (playmates.frames.camera_info).
Parameters: ``device`` (an index such as "0", a /dev/video* path, or a video file), ``width``,
``height``, ``fps``, ``frame_id`` (default ``<namespace>/camera_optical_frame``, e.g.
``jimmy/camera_optical_frame``, the frame the dynamixel node's /tf_static ends in),
``camera_file`` (default hw/camera.yaml). When frames stop coming (the camera was unplugged) the node
closes it and reopens with a growing delay (``reopen_min`` .. ``reopen_max`` s) until it is
back. A device that is missing at start is an error that lists the video devices present,
unless ``wait_for_device`` is true.
"""

from __future__ import annotations

import sys
import time
from typing import Any

from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import CameraInfo, Image

from playmates.frames import camera_info, frame_id
from playmates.perception import PerceptionError
from playmates.perception.camera import load_camera
from playmates.perception.devices import Backoff, open_camera
from playmates.perception.images import fill_image
from playmates_ros.qos import CAMERA_INFO
from playmates_ros.spin import run
from playmates_ros.tf import camera_info_message


class CameraNode(Node):
    """Read frames at ``fps`` and publish them; survive unplugging."""

    def __init__(self) -> None:
        super().__init__("camera")
        self.device = str(self.declare_parameter("device", "0").value)
        self.width = int(self.declare_parameter("width", 640).value)
        self.height = int(self.declare_parameter("height", 480).value)
        self.fps = float(self.declare_parameter("fps", 15.0).value)
        robot = self.get_namespace().strip("/").replace("/", "_")
        self.frame_id = str(self.declare_parameter("frame_id", "").value) or frame_id(robot, "camera_optical_frame")
        self.model = load_camera(self.declare_parameter("camera_file", "").value or None)
        self._calibration = None
        wait = bool(self.declare_parameter("wait_for_device", False).value)
        self.backoff = Backoff(float(self.declare_parameter("reopen_min", 0.5).value),
                               float(self.declare_parameter("reopen_max", 5.0).value))
        if self.fps <= 0 or self.width <= 0 or self.height <= 0:
            raise PerceptionError(f"camera: width, height and fps must be > 0, got {self.width}x{self.height} @ {self.fps}")
        self.pub = self.create_publisher(Image, "camera/image_raw", qos_profile_sensor_data)
        self.info_pub = self.create_publisher(CameraInfo, "camera/camera_info", CAMERA_INFO)
        self.cap: Any = None
        self.failures = 0
        self.frames = 0
        self.retry_at = 0.0
        try:
            self._open()
        except PerceptionError as exc:
            if not wait:
                raise
            self.get_logger().warning(f"{exc}; waiting for it")
            self.retry_at = time.monotonic() + self.backoff.delay()
        self.create_timer(1.0 / self.fps, self.on_tick)

    def _open(self) -> None:
        self.cap, (w, h, fps) = open_camera(self.device, self.width, self.height, self.fps)
        self.failures = 0
        note = "" if (w, h) == (self.width, self.height) else f" (asked for {self.width}x{self.height}: not supported)"
        self.get_logger().info(f"camera {self.device} open: {w}x{h} at {fps:.0f} fps{note}")

    def _close(self, why: str) -> None:
        if self.cap is not None:
            self.cap.release()
            self.cap = None
        delay = self.backoff.delay()
        self.retry_at = time.monotonic() + delay
        self.get_logger().warning(f"camera {self.device}: {why}; reopening in {delay:.1f} s")

    def on_tick(self) -> None:
        if self.cap is None:
            if time.monotonic() < self.retry_at:
                return
            try:
                self._open()
            except PerceptionError as exc:
                self._close(f"still unavailable ({exc})")
                return
        ok, frame = self.cap.read()
        if not ok or frame is None:
            self.failures += 1
            # A few bad reads happen on a healthy USB camera; many in a row mean it is gone.
            if self.failures >= 3:
                self._close("no frames (unplugged?)")
            return
        if self.failures or self.frames == 0:
            self.backoff.reset()
        self.failures = 0
        if frame.ndim == 2:
            import cv2

            frame = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
        msg = fill_image(Image(), frame)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.frame_id
        self.pub.publish(msg)
        h, w = frame.shape[:2]
        if self._calibration is None or (self._calibration.width, self._calibration.height) != (w, h):
            self._calibration = camera_info(self.model, w, h)
        self.info_pub.publish(camera_info_message(self._calibration, msg.header.stamp, self.frame_id))
        self.frames += 1

    def destroy_node(self) -> Any:
        if self.cap is not None:
            self.cap.release()
            self.cap = None
        return super().destroy_node()


def main(args: list[str] | None = None) -> int:
    try:
        return run(CameraNode, args)
    except PerceptionError as exc:
        print(f"camera: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
