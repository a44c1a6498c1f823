"""A robot's coordinate frames and the transforms between them, and its camera's calibration.

Frame names follow REP 105 (``odom``, ``base_link``) and the camera conventions of REP 103
(``camera_link`` x forward, y left, z up; ``camera_optical_frame`` x right, y down, z forward),
each prefixed with the robot's name so that two robots share one /tf: ``jimmy/odom``,
``jimmy/base_link``. The chain is the one the perception model and the renderer use
(playmates.perception.camera, playmates_sim.render)::

    map -> odom                  the robot's home pose on the playground (hw/playground.yaml),
                                 where its odometry starts: both robots in one tree
    odom -> base_link            dead-reckoned pose on the floor (the dynamixel node's odometry)
    base_link -> torso_link      rotation about z by the torso joint (torso_yaw), at the base origin
    torso_link -> neck_link      the neck tilt axis (hw/camera.yaml mounting.neck_axis), rotated
                                 about y by the neck joint (neck_tilt; positive looks down)
    neck_link -> camera_link     the optical centre on the neck (mounting.camera_offset), fixed
    camera_link -> camera_optical_frame   the fixed optical rotation (rpy -pi/2, 0, -pi/2)

``map`` (REP 105's world-fixed frame, the playground) is shared by both robots. The map -> odom
transform is the home pose, fixed: the behaviour's re-localisation from the objects' known places
(playmates.behaviour) is not published. odom -> base_link and the two joint transforms change with
the robot and go on /tf; map -> odom and the camera's two are fixed and go on /tf_static.
:func:`camera_info` is sensor_msgs/CameraInfo's content for the camera model at the
published resolution. Nothing here imports ROS; the nodes turn these into messages.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from playmates.perception.camera import CameraModel

__all__ = [
    "CameraCalibration",
    "FRAMES",
    "MAP",
    "RobotFrames",
    "Transform",
    "camera_info",
    "frame_id",
    "quaternion_about",
]

#: The frames of one robot, root first.
FRAMES = ("odom", "base_link", "torso_link", "neck_link", "camera_link", "camera_optical_frame")
#: The frame both robots share: the playground (REP 105's map).
MAP = "map"
#: camera_link (x forward, y left, z up) -> optical (x right, y down, z forward): rpy (-pi/2, 0, -pi/2).
OPTICAL_ROTATION = (-0.5, 0.5, -0.5, 0.5)


def frame_id(robot: str, name: str) -> str:
    """``jimmy``, ``base_link`` -> ``jimmy/base_link`` (no prefix for an empty robot name)."""
    return f"{robot}/{name}" if robot else name


def quaternion_about(axis: str, angle: float) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of a rotation by ``angle`` rad about the x, y or z axis."""
    half = angle / 2.0
    s, c = math.sin(half), math.cos(half)
    return {"x": (s, 0.0, 0.0, c), "y": (0.0, s, 0.0, c), "z": (0.0, 0.0, s, c)}[axis]


@dataclass(frozen=True)
class Transform:
    """The pose of ``child`` in ``parent``: a translation (m) and a rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class RobotFrames:
    """One robot's frame tree from its camera model and joint names (hw/camera.yaml, hw/<robot>.yaml)."""

    robot: str
    camera: CameraModel
    torso_joint: str = "torso_yaw"

    @property
    def neck_joint(self) -> str:
        return self.camera.neck_joint

    def name(self, frame: str) -> str:
        """The robot's own id of one of :data:`FRAMES`."""
        return frame_id(self.robot, frame)

    def static(self) -> list[Transform]:
        """The fixed transforms (/tf_static): the camera on the neck and its optical frame."""
        cam = self.camera
        return [
            Transform(self.name("neck_link"), self.name("camera_link"), (cam.offset_forward, 0.0, cam.offset_up)),
            Transform(self.name("camera_link"), self.name("camera_optical_frame"), rotation=OPTICAL_ROTATION),
        ]

    def joints(self, positions: Mapping[str, float]) -> list[Transform]:
        """The joint-driven transforms (/tf) at these joint angles (rad); missing joints at rest.

        A missing neck joint is at the camera model's default tilt, as the blob detector assumes.
        """
        torso = float(positions.get(self.torso_joint, 0.0))
        tilt = float(positions.get(self.neck_joint, self.camera.neck_default))
        return [
            Transform(self.name("base_link"), self.name("torso_link"), rotation=quaternion_about("z", torso)),
            Transform(self.name("torso_link"), self.name("neck_link"), (self.camera.neck_x, 0.0, self.camera.neck_z),
                      quaternion_about("y", tilt)),
        ]

    def home(self, x: float, y: float, yaw: float) -> Transform:
        """map -> odom: where the odometry starts, the home pose on the playground."""
        return Transform(MAP, self.name("odom"), (x, y, 0.0), quaternion_about("z", yaw))

    def odometry(self, x: float, y: float, yaw: float) -> Transform:
        """odom -> base_link for a pose on the floor."""
        return Transform(self.name("odom"), self.name("base_link"), (x, y, 0.0), quaternion_about("z", yaw))


@dataclass(frozen=True)
class CameraCalibration:
    """sensor_msgs/CameraInfo's fields for one resolution (row-major K, R, P)."""

    width: int
    height: int
    distortion_model: str
    d: tuple[float, ...]
    k: tuple[float, ...]
    r: tuple[float, ...]
    p: tuple[float, ...]


def camera_info(camera: CameraModel, width: int, height: int) -> CameraCalibration:
    """The calibration of ``camera`` at ``width`` x ``height`` (intrinsics scaled from hw/camera.yaml).

    Five (or four) OpenCV coefficients are the ``plumb_bob`` model, eight ``rational_polynomial``.
    P is K with a zero fourth column: a monocular camera whose images are not rectified.
    """
    cam = camera.scaled(width, height)
    d = tuple(float(v) for v in cam.distortion)
    if len(d) == 4:
        d = (*d, 0.0)
    model = "rational_polynomial" if len(d) == 8 else "plumb_bob"
    k = (cam.fx, 0.0, cam.cx, 0.0, cam.fy, cam.cy, 0.0, 0.0, 1.0)
    r = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    p = (cam.fx, 0.0, cam.cx, 0.0, 0.0, cam.fy, cam.cy, 0.0, 0.0, 0.0, 1.0, 0.0)
    return CameraCalibration(width, height, model, d, k, r, p)
