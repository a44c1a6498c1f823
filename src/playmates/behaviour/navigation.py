"""Getting to an object and back: go-to-pose on wheel odometry, then a vision distance check.

Sect. 6.1: the robot "first navigates to a known location that is approximately in front of the
desired object. Then it uses the location of the object in the camera image [...] to adjust its
distance". The first part is a turn-drive-turn controller on odometry (a differential drive on
a smooth floor needs nothing more; a planner library would bring a map and costmaps this
playground does not have). The second part measures the distance of the blob straight ahead,
drives by the error, and measures again.

Poses are in the odometry frame, whose origin is the robot's home pose (the dynamixel node starts
integrating wheel odometry at zero there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from playmates.behaviour import BehaviourError
from playmates.behaviour.signals import Blob, BlobFrame, Pose2D


def wrap(angle: float) -> float:
    """Return ``angle`` wrapped to (-pi, pi]."""
    a = math.fmod(angle + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def to_odom(home: Pose2D, x: float, y: float) -> tuple[float, float]:
    """Map a playground point into the odometry frame of a robot that started at ``home``."""
    dx, dy = x - home.x, y - home.y
    c, s = math.cos(-home.yaw), math.sin(-home.yaw)
    return c * dx - s * dy, s * dx + c * dy


@dataclass(frozen=True)
class Limits:
    """Speeds, gains and tolerances of the go-to-pose controller."""

    max_linear: float = 0.15  # m/s
    max_angular: float = 1.0  # rad/s
    k_linear: float = 1.5  # 1/s
    k_angular: float = 2.5  # 1/s
    position_tolerance: float = 0.01  # m
    heading_tolerance: float = 0.12  # rad: turn in place before driving when off by more
    yaw_tolerance: float = 0.04  # rad
    min_linear: float = 0.02  # m/s, below this the wheels stall

    def check(self) -> None:
        for name, value in vars(self).items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise BehaviourError(f"navigation limit {name} must be a positive number, got {value!r}")


class GoToPose:
    """Turn towards the goal, drive to it (backwards when it is behind), turn to its yaw."""

    def __init__(self, goal: Pose2D, limits: Limits, *, final_yaw: bool = True) -> None:
        self.goal = goal
        self.limits = limits
        self.final_yaw = final_yaw
        self._driving = False

    def remaining(self, pose: Pose2D) -> float:
        return math.hypot(self.goal.x - pose.x, self.goal.y - pose.y)

    def step(self, pose: Pose2D) -> tuple[float, float, bool]:
        """Return (linear, angular, arrived) for the current pose."""
        lim = self.limits
        dx, dy = self.goal.x - pose.x, self.goal.y - pose.y
        distance = math.hypot(dx, dy)
        if distance > lim.position_tolerance:
            bearing = wrap(math.atan2(dy, dx) - pose.yaw)
            sign = 1.0
            if abs(bearing) > math.pi / 2:  # behind: reverse instead of turning round
                bearing, sign = wrap(bearing + math.pi), -1.0
            # Hysteresis: once driving, tolerate twice the heading error before stopping to turn.
            tolerance = lim.heading_tolerance * (2.0 if self._driving else 1.0)
            angular = max(-lim.max_angular, min(lim.max_angular, lim.k_angular * bearing))
            if abs(bearing) > tolerance:
                self._driving = False
                return 0.0, angular, False
            self._driving = True
            speed = min(lim.max_linear, max(lim.min_linear, lim.k_linear * distance))
            return sign * speed, angular, False
        self._driving = False
        if self.final_yaw:
            error = wrap(self.goal.yaw - pose.yaw)
            if abs(error) > lim.yaw_tolerance:
                return 0.0, max(-lim.max_angular, min(lim.max_angular, lim.k_angular * error)), False
        return 0.0, 0.0, True


@dataclass(frozen=True)
class Standoff:
    """Where to stand for an object: geometry of the robot base and the approach margin."""

    base_front: float = 0.07  # m, odometry origin (base centre) to the front of the base
    margin: float = 0.05  # m, stop this much farther than the nominal distance, then adjust
    # m: nearer than this the object reaches the bottom of the image with the neck down (a
    # 0.12 m sphere at 0.15 m is cut by the image edge), so it is measured from here at least
    # and the rest is driven on odometry.
    measure_from: float = 0.20

    def pose(self, home: Pose2D, object_xy: tuple[float, float], distance: float,
             heading: float = 0.0) -> Pose2D:
        """The odometry pose in front of the object, facing it along the home heading.

        ``home`` is the odometry frame's pose in the playground (the home pose until the robot
        re-localises, playmates.behaviour.localisation) and ``heading`` the home heading in the
        odometry frame (0 until then). ``distance`` is object centre to the front of the base
        (docs/architecture.md).
        """
        ox, oy = to_odom(home, *object_xy)
        back = max(distance + self.margin, self.measure_from) + self.base_front
        return Pose2D(ox - back * math.cos(heading), oy - back * math.sin(heading), heading)


def map_distance(home: Pose2D, object_xy: tuple[float, float], pose: Pose2D, base_front: float) -> float:
    """Where the known place says the object is: along the heading, from the front of the base."""
    ox, oy = to_odom(home, *object_xy)
    return (ox - pose.x) * math.cos(pose.yaw) + (oy - pose.y) * math.sin(pose.yaw) - base_front


def target_blob(frame: BlobFrame) -> Blob | None:
    """The blob the robot stands in front of: the one nearest the optical axis with a distance."""
    ranged = [b for b in frame.blobs if math.isfinite(b.distance) and b.distance > 0.0]
    if not ranged:
        return None
    return min(ranged, key=lambda b: abs(b.bearing))


@dataclass(frozen=True)
class Adjustment:
    """Vision distance adjustment settings."""

    tolerance: float = 0.015  # m, accept the distance when within this of the nominal value
    max_steps: int = 4  # measure-and-drive cycles before giving up
    max_bearing: float = 0.35  # rad, a blob farther off-axis is not "in front"
    settle: float = 0.3  # s after stopping before a frame counts (the camera pipeline lags)
    max_step: float = 0.15  # m, one drive never goes farther than this on one estimate
    max_disagreement: float = 0.10  # m between the image's distance and the known place's: not trusted
    blind_wait: float = 0.5  # s without the object in front after a drive: it is below the image

    @staticmethod
    def predicted(measured: float, at: Pose2D, pose: Pose2D) -> float:
        """The distance now, from one measured at pose ``at`` and the odometry since.

        Close up, the object can pass below the bottom of the image; the last measurement and
        the distance driven since then still say where it is.
        """
        forward = (pose.x - at.x) * math.cos(at.yaw) + (pose.y - at.y) * math.sin(at.yaw)
        return measured - forward

    def nudge(self, pose: Pose2D, error: float) -> Pose2D:
        """The pose ``error`` metres ahead of ``pose`` (behind when negative, at most max_step)."""
        error = max(-self.max_step, min(self.max_step, error))
        return Pose2D(pose.x + error * math.cos(pose.yaw), pose.y + error * math.sin(pose.yaw), pose.yaw)
