"""Robot bodies: where each robot stands and where its arms, torso and neck point.

A body reads nothing but its servos' present positions and speeds: wheel speeds (wheel mode)
integrate into the pose on the floor by differential-drive kinematics, and the arm, torso and
neck joints follow the joint servos through the offsets and directions of hw/<robot>.yaml.
Hand positions come from playmates.dynamixel.kinematics, the functions the driver plans its
grasps with, so the world and the driver cannot disagree about geometry; the torso yaw turns
both shoulders about the base's vertical axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from playmates.dynamixel import kinematics
from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.robot import NECK_JOINT, RobotDescription
from playmates.dynamixel.robot import load_robot as _load_description
from playmates_sim import SimError
from playmates_sim.layout import Pose
from playmates_sim.outcomes import ActionTable

TORSO_JOINT = "torso_yaw"


@dataclass(frozen=True)
class RobotModel:
    """What the world needs of hw/<robot>.yaml, on top of the driver's validated description."""

    description: RobotDescription
    table: ActionTable
    camera_position: tuple[float, float, float]

    @property
    def name(self) -> str:
        return self.description.name

    @property
    def base_front(self) -> float:
        return self.description.base_front

    @property
    def arms(self):
        return self.description.arms

    @property
    def neck_joint(self) -> str:
        return NECK_JOINT

    @property
    def torso_joint(self) -> str:
        return str(self.description.actions.get("torso", {}).get("joint", TORSO_JOINT))

    def servo_ids(self) -> list[int]:
        return list(self.description.ids)


def model_from_description(description: RobotDescription) -> RobotModel:
    """Wrap a RobotDescription; its ``actions:`` give the bins of the executed parameters."""
    actions = description.actions
    try:
        nominals = {
            "distance": actions["distance"],
            "speed": actions["poke"]["speed"],
            "width": actions["grasp"]["width"],
        }
    except (KeyError, TypeError) as exc:
        raise SimError(
            f"robot description {description.path}: actions needs distance, poke.speed and grasp.width ({exc} missing)"
        ) from None
    camera = description.raw.get("geometry", {}).get("camera", {})
    position = tuple(float(v) for v in camera.get("position", (0.03, 0.0, 0.30)))
    return RobotModel(description, ActionTable.from_nominals(nominals, str(description.path)), position)


def load_robot(name_or_path: str | Path) -> RobotModel:
    """Load hw/<name>.yaml (or a path) through the driver's validation, as the world's model."""
    try:
        return model_from_description(_load_description(name_or_path))
    except DynamixelError as exc:
        raise SimError(str(exc)) from exc


@dataclass
class Body:
    """One robot's body: pose on the floor and joint angles, integrated in sim time."""

    model: RobotModel
    pose: Pose
    joints: dict[str, float] = field(default_factory=dict)  # rad, robot convention
    speeds: dict[str, float] = field(default_factory=dict)  # rad/s, robot convention
    wheel_speeds: tuple[float, float] = (0.0, 0.0)  # left, right wheel rad/s (forward +)
    odometer: float = 0.0  # metres driven, for ground truth

    def set_servo_state(self, positions: dict[int, float], speeds: dict[int, float]) -> None:
        """Joint and wheel state from servo angles (rad from centre) and speeds (rad/s) by id."""
        d = self.model.description
        for joint in d.joints:
            if joint.id in positions:
                self.joints[joint.name] = (positions[joint.id] - joint.offset) * joint.direction
            if joint.id in speeds:
                self.speeds[joint.name] = joint.direction * speeds[joint.id]
        left, right = d.wheel("left_wheel"), d.wheel("right_wheel")
        self.wheel_speeds = (left.direction * speeds.get(left.id, 0.0), right.direction * speeds.get(right.id, 0.0))

    def read_bus(self, bus) -> None:
        """Joint angles, joint speeds and wheel speeds from a VirtualBus built for this robot."""
        self.joints.update(bus.joint_positions())
        self.speeds.update(bus.joint_velocities())
        wheels = bus.wheel_speeds()
        self.wheel_speeds = (wheels.get("left_wheel", 0.0), wheels.get("right_wheel", 0.0))

    def integrate(self, dt: float) -> None:
        """Differential drive: advance the pose by the wheel speeds over ``dt`` (midpoint rule)."""
        left, right = self.wheel_speeds
        d = self.model.description
        v = d.wheel_radius * (left + right) / 2.0
        w = d.wheel_radius * (right - left) / d.track
        if v == 0.0 and w == 0.0:
            return
        yaw_mid = self.pose.yaw + w * dt / 2.0
        x = self.pose.x + v * dt * math.cos(yaw_mid)
        y = self.pose.y + v * dt * math.sin(yaw_mid)
        yaw = math.atan2(math.sin(self.pose.yaw + w * dt), math.cos(self.pose.yaw + w * dt))
        self.pose = Pose(x, y, yaw)
        self.odometer += abs(v) * dt

    # --- kinematics -----------------------------------------------------------------------------

    def q(self, joint: str) -> float:
        return self.joints.get(joint, 0.0)

    def to_world(self, p: np.ndarray) -> np.ndarray:
        """A point of the base frame (x forward, y left, z up) in world coordinates."""
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        return np.array([self.pose.x + c * p[0] - s * p[1], self.pose.y + s * p[0] + c * p[1], p[2]])

    def to_base(self, x: float, y: float) -> tuple[float, float]:
        """A floor point in world coordinates in the base frame."""
        dx, dy = x - self.pose.x, y - self.pose.y
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        return c * dx + s * dy, -s * dx + c * dy

    def _torso(self) -> np.ndarray:
        yaw = self.q(self.model.torso_joint)
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    def arm_points(self, side: str) -> tuple[np.ndarray, np.ndarray]:
        """Shoulder and hand of one arm in the base frame (torso yaw applied)."""
        shoulder = np.asarray(self.model.arms[side].shoulder, dtype=float)
        hand = kinematics.hand_position(self.model.description, side, self.joints)
        rot = self._torso()
        return rot @ shoulder, rot @ hand

    def hand_gap(self) -> float:
        """Distance between the two hands (m): the opening of a grasp."""
        return kinematics.hand_gap(self.model.description, self.joints)

    def neck_tilt(self) -> float:
        return self.q(self.model.neck_joint)

    def moving(self, threshold: float = 0.05) -> bool:
        """Whether any joint or wheel servo is turning (for servo whine)."""
        return any(abs(v) > threshold for v in self.speeds.values()) or any(
            abs(w) > threshold for w in self.wheel_speeds
        )

    def front_distance(self, x: float, y: float) -> float:
        """Distance of a floor point from the front of the base, along the robot's x axis."""
        bx, _ = self.to_base(x, y)
        return bx - self.model.base_front
