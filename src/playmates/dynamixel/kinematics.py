"""Arm and wheel kinematics: where the hands are, how wide a grasp closes, wheels <-> twist.

The simulated world uses the same functions to turn the servos' joint angles into hand
positions (to classify a grasp by the gap between the hands) and wheel speeds into body motion,
so the driver and the world cannot disagree about geometry.

Arm model (hw/<robot>.yaml ``geometry``): shoulder at a fixed point of the base frame (x forward,
y left, z up), proximal pitch joint (0 = hanging down, + = forward), then roll (+ = toward the
midline), then an elbow flexing forward; straight links ``upper_arm`` and ``forearm``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from playmates.dynamixel.errors import DynamixelError
from playmates.dynamixel.robot import RobotDescription


def _pitch(q: float) -> np.ndarray:
    # Rotation about y that carries the hanging direction (0, 0, -1) to (sin q, 0, -cos q).
    c, s = math.cos(q), math.sin(q)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def _roll(q: float) -> np.ndarray:
    c, s = math.cos(q), math.sin(q)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def hand_position(robot: RobotDescription, side: str, joints: dict[str, float]) -> np.ndarray:
    """Position (x, y, z) of the hand of arm ``side`` in the base frame for joint angles (rad)."""
    arm = robot.arms[side]
    inward = -1.0 if side == "left" else 1.0  # + roll moves the left hand to -y, the right to +y
    pitch, roll, elbow = (joints.get(arm.pitch, 0.0), joints.get(arm.roll, 0.0), joints.get(arm.elbow, 0.0))
    down = np.array([0.0, 0.0, -1.0])
    local = robot.upper_arm * down + _pitch(elbow) @ (robot.forearm * down)
    return np.asarray(arm.shoulder) + _pitch(pitch) @ _roll(inward * roll) @ local


def hand_gap(robot: RobotDescription, joints: dict[str, float]) -> float:
    """Distance between the two hands (m) for joint angles (rad)."""
    return float(np.linalg.norm(hand_position(robot, "left", joints) - hand_position(robot, "right", joints)))


def grasp_roll(robot: RobotDescription, width: float, pose: dict[str, float]) -> float:
    """Shoulder roll (same on both arms) that closes the hands to a gap of ``width`` m.

    ``pose`` gives the other arm joints (pitch, elbow). Solved by bisection on the roll range
    both arms' limits allow, up to the roll where the hands meet (past it they cross and the
    distance grows again).
    """
    left, right = robot.joint(robot.arms["left"].roll), robot.joint(robot.arms["right"].roll)
    lo, hi = max(left.min, right.min), min(left.max, right.max)

    def gap(r: float) -> float:
        q = dict(pose)
        q[left.name] = q[right.name] = r
        return hand_gap(robot, q)

    hi = min((lo + (hi - lo) * k / 400.0 for k in range(401)), key=gap)
    if not gap(hi) <= width <= gap(lo):
        raise DynamixelError(
            f"grasp width {width:.3f} m is out of reach of {robot.name}'s arms: gaps from "
            f"{gap(hi):.3f} to {gap(lo):.3f} m are possible with the roll limits [{lo}, {hi}]"
        )
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if gap(mid) > width:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class WheelGeometry:
    radius: float
    track: float
    max_speed: float

    @classmethod
    def of(cls, robot: RobotDescription) -> WheelGeometry:
        return cls(robot.wheel_radius, robot.track, robot.wheel_max_speed)

    def wheel_speeds(self, linear: float, angular: float) -> tuple[float, float]:
        """(left, right) wheel speeds in rad/s for a twist; scaled down together past max speed."""
        left = (linear - angular * self.track / 2.0) / self.radius
        right = (linear + angular * self.track / 2.0) / self.radius
        peak = max(abs(left), abs(right))
        if peak > self.max_speed:
            left, right = left * self.max_speed / peak, right * self.max_speed / peak
        return left, right

    def twist(self, left: float, right: float) -> tuple[float, float]:
        """(linear m/s, angular rad/s) of the base for wheel speeds in rad/s."""
        return (self.radius * (left + right) / 2.0, self.radius * (right - left) / self.track)


@dataclass
class Odometry:
    """Dead reckoning from wheel speeds: integrates the base pose (x, y, yaw) in its start frame."""

    geometry: WheelGeometry
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    linear: float = 0.0
    angular: float = 0.0

    def update(self, left: float, right: float, dt: float) -> None:
        """Advance by ``dt`` s at wheel speeds (rad/s) measured over that interval."""
        self.linear, self.angular = self.geometry.twist(left, right)
        if dt <= 0:
            return
        mid = self.yaw + 0.5 * self.angular * dt
        self.x += self.linear * math.cos(mid) * dt
        self.y += self.linear * math.sin(mid) * dt
        self.yaw = math.atan2(math.sin(self.yaw + self.angular * dt), math.cos(self.yaw + self.angular * dt))
