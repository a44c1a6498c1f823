"""Go-to-pose on odometry and the standing pose in front of an object."""

from __future__ import annotations

import math

import pytest

from playmates.behaviour import BehaviourError
from playmates.behaviour.navigation import GoToPose, Limits, Standoff, to_odom, wrap
from playmates.behaviour.places import load_playground, parse_playground
from playmates.behaviour.signals import Pose2D


def drive(goal: Pose2D, start: Pose2D, final_yaw: bool = True, dt: float = 0.05, limit: float = 60.0):
    controller, pose, t, reversed_ = GoToPose(goal, Limits(), final_yaw=final_yaw), start, 0.0, False
    while t < limit:
        v, w, arrived = controller.step(pose)
        if arrived:
            return pose, t, reversed_
        reversed_ |= v < 0
        yaw = pose.yaw + w * dt
        pose = Pose2D(pose.x + v * dt * math.cos(yaw), pose.y + v * dt * math.sin(yaw), yaw)
        t += dt
    raise AssertionError(f"did not arrive: {pose}")


@pytest.mark.parametrize("goal", [Pose2D(0.5, 0.3, 0.0), Pose2D(0.4, -0.36, 0.0), Pose2D(0.0, 0.0, 0.0),
                                  Pose2D(-0.3, 0.1, 1.0)])
def test_arrives_within_tolerance(goal):
    pose, _, _ = drive(goal, Pose2D(0.05, -0.02, 0.2))
    assert math.hypot(pose.x - goal.x, pose.y - goal.y) <= Limits().position_tolerance + 1e-9
    assert abs(wrap(pose.yaw - goal.yaw)) <= Limits().yaw_tolerance


def test_a_goal_behind_is_reached_by_reversing_not_turning_round():
    pose, t, reversed_ = drive(Pose2D(0.0, 0.0, 0.0), Pose2D(0.5, 0.05, 0.0))
    assert reversed_ and t < 10.0


def test_jennys_standing_pose_faces_the_object_from_her_side():
    playground = load_playground()
    jenny = playground.home("jenny")
    place = playground.place("small-green")  # at (0.80, 0.36); Jenny at (1.60, 0, pi)
    ox, oy = to_odom(jenny, place.x, place.y)
    assert ox == pytest.approx(0.80) and oy == pytest.approx(-0.36)
    standoff = Standoff(base_front=0.09, margin=0.05, measure_from=0.20)
    far = standoff.pose(jenny, (place.x, place.y), 0.24)  # nominal + margin
    assert far == Pose2D(pytest.approx(0.80 - 0.24 - 0.05 - 0.09), pytest.approx(-0.36), 0.0)
    close = standoff.pose(jenny, (place.x, place.y), 0.10)  # measured from 0.20 m at least
    assert close == Pose2D(pytest.approx(0.80 - 0.20 - 0.09), pytest.approx(-0.36), 0.0)


def test_wrap():
    assert wrap(3 * math.pi) == pytest.approx(math.pi)
    assert wrap(-math.pi / 2 - 2 * math.pi) == pytest.approx(-math.pi / 2)


def test_layout_errors_name_the_key():
    with pytest.raises(BehaviourError, match=r"objects\[0\].position"):
        parse_playground({"objects": [{"id": "a", "colour": "green", "size": "small", "position": [1]}],
                          "robots": {"jimmy": {"home": [0, 0, 0]}}}, "x.yaml")
    with pytest.raises(BehaviourError, match="robots.jimmy.home"):
        parse_playground({"objects": [{"colour": "green", "size": "small", "position": [1, 2]}],
                          "robots": {"jimmy": {}}}, "x.yaml")
    with pytest.raises(BehaviourError, match="no layout 'nowhere'"):
        load_playground("nowhere")
