"""Frames from a running camera topic, for re-calibrating a robot where it stands.

Here among the tools, not in playmates.perception: the perception core stays free of ROS.

``playmates perception calibrate --from-detector --camera-topic /jimmy/camera/image_raw`` takes
its frames from here: a subscriber (best effort, so it matches the camera's sensor-data
writer) in an rclpy context of its own, so the calibration command stays an ordinary command
that ends when it has its frames.
"""

from __future__ import annotations

import queue
import threading
from types import TracebackType
from typing import Any

import numpy as np

from playmates.perception import PerceptionError

__all__ = ["CameraTopic"]


class CameraTopic:
    """A callable that returns the next frame of ``topic`` (BGR8), or None after ``timeout`` s."""

    def __init__(self, topic: str, timeout: float = 10.0, domain_id: int | None = None) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from sensor_msgs.msg import Image

        self.topic, self.timeout = topic, timeout
        self.received = 0
        self.refused: set[str] = set()
        self._frames: queue.Queue[np.ndarray] = queue.Queue(maxsize=4)
        self._context = Context()
        # The command's own handler turns Ctrl-C into KeyboardInterrupt; rclpy must not take it.
        rclpy.init(args=[], context=self._context, domain_id=domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self._node = Node("perception_calibrate", context=self._context, start_parameter_services=False)
        self._node.create_subscription(Image, topic, self._on_image,
                                       QoSProfile(depth=2, reliability=ReliabilityPolicy.BEST_EFFORT))
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        self._stop = threading.Event()
        self._shutdown_exc = ExternalShutdownException
        self._thread = threading.Thread(target=self._spin, name="camera-topic")
        self._thread.start()

    def _spin(self) -> None:
        try:
            while not self._stop.is_set() and self._context.ok():
                self._executor.spin_once(timeout_sec=0.1)
        except self._shutdown_exc:
            pass

    def _on_image(self, msg: Any) -> None:
        from playmates.view.node import image_array

        image = image_array(msg)
        if image is None or image.ndim != 3:
            self.refused.add(msg.encoding)
            return
        self.received += 1
        try:
            self._frames.put_nowait(image)
        except queue.Full:  # keep the newest: the light may be changing
            try:
                self._frames.get_nowait()
            except queue.Empty:
                pass
            self._frames.put_nowait(image)

    def __call__(self) -> np.ndarray | None:
        try:
            return self._frames.get(timeout=self.timeout)
        except queue.Empty:
            return None

    def __str__(self) -> str:
        return f"camera topic {self.topic}"

    def check(self) -> None:
        """Raise PerceptionError saying why no frame came, when none did."""
        if self.received:
            return
        if self.refused:
            raise PerceptionError(f"{self.topic}: frames came in encodings {', '.join(sorted(self.refused))}; "
                                  "calibration needs colour frames (bgr8, rgb8, bgra8 or rgba8)")
        publishers = self._node.count_publishers(self.topic)
        where = (f"{publishers} publisher(s) but no frame" if publishers
                 else "no publisher (is the camera node running, and on this ROS_DOMAIN_ID?)")
        raise PerceptionError(f"no frame on {self.topic} within {self.timeout:g} s: {where}")

    def close(self) -> None:
        self._stop.set()
        self._thread.join(5.0)
        self._executor.shutdown(timeout_sec=1.0)
        self._node.destroy_node()
        self._context.try_shutdown()

    def __enter__(self) -> CameraTopic:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.close()
