"""Arm and wheel kinematics and the motion plans, without a bus."""

from __future__ import annotations

import math

import numpy as np
import pytest

from playmates.dynamixel import DynamixelError, load_robot
from playmates.dynamixel.kinematics import Odometry, WheelGeometry, grasp_roll, hand_gap, hand_position
from playmates.dynamixel.motion import plan

ROBOT = load_robot("jimmy")
REACH = ROBOT.upper_arm + ROBOT.forearm


def test_arm_forward_kinematics_follows_the_documented_conventions():
    shoulder = np.array(ROBOT.arms["left"].shoulder)
    hanging = hand_position(ROBOT, "left", {})
    assert hanging == pytest.approx(shoulder + [0, 0, -REACH])
    forward = hand_position(ROBOT, "left", {"left_shoulder_pitch": math.pi / 2})
    assert forward == pytest.approx(shoulder + [REACH, 0, 0], abs=1e-9)
    # + roll moves each hand toward the midline; the arms mirror each other.
    for side, sign in (("left", -1), ("right", 1)):
        arm = ROBOT.arms[side]
        q = {arm.pitch: math.pi / 2, arm.roll: 0.3}
        moved = hand_position(ROBOT, side, q)[1] - arm.shoulder[1]
        assert moved == pytest.approx(sign * REACH * math.sin(0.3))
    bent = hand_position(ROBOT, "left", {"left_elbow": math.pi / 2})
    assert bent == pytest.approx(shoulder + [ROBOT.forearm, 0, -ROBOT.upper_arm])


@pytest.mark.parametrize("width", [0.04, 0.09, 0.14])
def test_grasp_roll_gives_the_width(width):
    pose = dict(ROBOT.actions["grasp"]["open"])
    roll = grasp_roll(ROBOT, width, pose)
    pose["left_shoulder_roll"] = pose["right_shoulder_roll"] = roll
    assert hand_gap(ROBOT, pose) == pytest.approx(width, abs=1e-6)


def test_an_unreachable_grasp_width_is_an_error_with_the_range():
    with pytest.raises(DynamixelError, match="out of reach .* gaps from 0.000 to 0.3"):
        grasp_roll(ROBOT, 0.6, dict(ROBOT.actions["grasp"]["open"]))


def test_wheel_speeds_and_odometry():
    geometry = WheelGeometry.of(ROBOT)
    left, right = geometry.wheel_speeds(0.1, 0.0)
    assert left == right == pytest.approx(0.1 / ROBOT.wheel_radius)
    left, right = geometry.wheel_speeds(10.0, 1.0)  # past top speed: scaled, curvature kept
    assert max(abs(left), abs(right)) == pytest.approx(ROBOT.wheel_max_speed)
    assert geometry.twist(left, right)[1] / geometry.twist(left, right)[0] == pytest.approx(0.1)
    odo = Odometry(geometry)
    left, right = geometry.wheel_speeds(0.05, 0.5)  # a circle of radius 0.1 m
    for _ in range(int(round(2 * math.pi / 0.5 / 0.01))):
        odo.update(left, right, 0.01)
    assert (odo.x, odo.y) == pytest.approx((0.0, 0.0), abs=2e-3)


def test_plans_realise_the_action_values():
    poke = plan(ROBOT, "poke", "medium")
    assert [p.name for p in poke.phases] == ["ready", "sweep", "return"]
    joint = ROBOT.actions["poke"]["joint"]
    assert poke.phases[1].speeds == {joint: 3.0}
    assert poke.phases[0].speeds[joint] <= 1.5 and poke.phases[2].speeds[joint] <= 1.5
    assert poke.joints == {"right_shoulder_pitch", "right_shoulder_roll", "right_elbow"}
    grasp = plan(ROBOT, "grasp", "large")
    close = grasp.phases[1]
    assert set(close.goals) == {"left_shoulder_roll", "right_shoulder_roll"} and close.hold == 0.5
    assert plan(ROBOT, "home").joints == set(ROBOT.joint_names)
    with pytest.raises(DynamixelError, match="known: small, medium, large"):
        plan(ROBOT, "grasp", "huge")
