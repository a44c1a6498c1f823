"""blob_detector: colour blobs in camera/image_raw, with bearing, distance and size class (Sect. 6.1).

Subscribes camera/image_raw (sensor_msgs/Image) and joint_states (the neck tilt, joint
``neck_joint``; the ``neck_tilt`` parameter is used until joint_states arrive), publishes
blobs (playmates_msgs/BlobArray) and, only when someone subscribes or ``debug_image`` is true,
blobs/debug_image. Every colour template field is a parameter ``<colour>.<field>`` (e.g.
``pink.hue_min``) that can be changed while the node runs.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from playmates_msgs.msg import Blob, BlobArray
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image, JointState

from playmates.perception import PerceptionError
from playmates.perception.blobs import BlobDetector, DetectorSettings, draw_blobs
from playmates.perception.camera import load_camera
from playmates.perception.images import fill_image, image_to_bgr
from playmates.perception.templates import PARAMETER_FIELDS, load_templates
from playmates_ros.spin import run

_SETTINGS = ("merge_gap", "merge_max_aspect", "merge_min_fill", "size_tolerance")


class BlobDetectorNode(Node):
    """camera/image_raw -> blobs (+ blobs/debug_image on demand)."""

    def __init__(self) -> None:
        super().__init__("blob_detector")
        colours_file = self.declare_parameter("colours_file", "").value
        camera_file = self.declare_parameter("camera_file", "").value
        templates = load_templates(colours_file or None)
        camera = load_camera(camera_file or None)
        self.neck_joint = self.declare_parameter("neck_joint", camera.neck_joint).value
        self.neck_param = float(self.declare_parameter("neck_tilt", float(camera.neck_default)).value)
        self.debug_enabled = bool(self.declare_parameter("debug_image", False).value)
        defaults = templates.detector  # the colours file's detector: section
        scale = int(self.declare_parameter("scale", defaults.scale).value)
        values = {name: float(self.declare_parameter(name, float(getattr(defaults, name))).value) for name in _SETTINGS}
        for name, template in templates.colours.items():
            for field in PARAMETER_FIELDS:
                self.declare_parameter(f"{name}.{field}", int(getattr(template, field)))
        self.detector = BlobDetector(templates, camera, DetectorSettings(**{**defaults.__dict__, "scale": scale, **values}))
        self.neck_measured: float | None = None
        self.add_on_set_parameters_callback(self.on_parameters)
        self.blobs_pub = self.create_publisher(BlobArray, "blobs", qos_profile_sensor_data)
        self.debug_pub = self.create_publisher(Image, "blobs/debug_image", qos_profile_sensor_data)
        self.create_subscription(Image, "camera/image_raw", self.on_image, qos_profile_sensor_data)
        self.create_subscription(JointState, "joint_states", self.on_joints, qos_profile_sensor_data)
        self._bad_frames = 0
        self._debugging = False
        self.get_logger().info(
            f"detecting {', '.join(templates.colours)} in {self.resolve_topic_name('camera/image_raw')}; "
            f"neck tilt from joint_states[{self.neck_joint}], {self.neck_param:.2f} rad until then")

    def on_parameters(self, params: list[Any]) -> Any:
        """Validate and apply template and detector parameters while running."""
        changes: dict[str, dict[str, int]] = {}
        settings = {}
        for p in params:
            colour, _, field = p.name.partition(".")
            if field in PARAMETER_FIELDS and colour in self.detector.templates.colours:
                if not isinstance(p.value, int) or isinstance(p.value, bool):
                    return SetParametersResult(successful=False, reason=f"{p.name} must be an integer")
                changes.setdefault(colour, {})[field] = p.value
            elif p.name in _SETTINGS:
                settings[p.name] = float(p.value)
            elif p.name == "scale":
                settings["scale"] = int(p.value)
            elif p.name == "neck_tilt":
                self.neck_param = float(p.value)
            elif p.name == "debug_image":
                self.debug_enabled = bool(p.value)
        try:
            new_templates = {c: self.detector.templates.colours[c].with_values(**v) for c, v in changes.items()}
            new_settings = DetectorSettings(**{**self.detector.settings.__dict__, **settings}) if settings else None
        except PerceptionError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        for template in new_templates.values():
            self.detector.set_template(template)
            self.get_logger().info(f"colour template {template.name} now {template.to_yaml()}")
        if new_settings is not None:
            self.detector.settings = new_settings
        return SetParametersResult(successful=True)

    def on_joints(self, msg: Any) -> None:
        try:
            i = list(msg.name).index(self.neck_joint)
        except ValueError:
            return
        if i < len(msg.position) and math.isfinite(msg.position[i]):
            self.neck_measured = float(msg.position[i])

    def on_image(self, msg: Any) -> None:
        try:
            image = image_to_bgr(msg)
            neck = self.neck_measured if self.neck_measured is not None else self.neck_param
            blobs = self.detector.detect(image, neck)
        except PerceptionError as exc:
            self._bad_frames += 1
            if self._bad_frames in (1, 10, 100) or self._bad_frames % 1000 == 0:
                self.get_logger().warning(f"dropped frame {self._bad_frames}: {exc}")
            return
        out = BlobArray()
        out.header = msg.header
        out.neck_angle = float(neck)
        out.blobs = [self._blob_msg(b) for b in blobs]
        self.blobs_pub.publish(out)
        wanted = self.debug_enabled or self.debug_pub.get_subscription_count() > 0
        if wanted != self._debugging:
            # Drawing costs a copy of the frame; it is only done while someone looks.
            self._debugging = wanted
            self.get_logger().info("publishing blobs/debug_image" if wanted
                                   else "no one subscribes to blobs/debug_image: not drawing it")
        if wanted:
            debug = fill_image(Image(), draw_blobs(image, blobs, self.detector.templates))
            debug.header = msg.header
            self.debug_pub.publish(debug)

    @staticmethod
    def _blob_msg(b: Any) -> Any:
        x, y, w, h = b.bbox
        return Blob(colour=b.colour, size_class=b.size_class, centroid_x=float(b.centroid_x),
                    centroid_y=float(b.centroid_y), area=int(b.area), bbox_x=int(x), bbox_y=int(y),
                    bbox_width=int(w), bbox_height=int(h), bearing=float(b.bearing), distance=float(b.distance))


def main(args: list[str] | None = None) -> int:
    try:
        return run(BlobDetectorNode, args)
    except PerceptionError as exc:
        print(f"blob_detector: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
