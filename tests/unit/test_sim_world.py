"""The world classifies what the virtual servos physically did, and judges it by the setting.

These tests move the virtual servos through their control tables (as the driver's writes
would), step the world in sim time and check the executed parameters it reads back: poke speed,
grasp width, distance after driving on the wheels. The through-the-driver versions are in
tests/node/test_sim_bridge.py.
"""

from __future__ import annotations

import math

import pytest

from playmates.dynamixel.control_table import AX12A, direction_bit_from_signed, speed_to_units
from playmates.dynamixel.kinematics import grasp_roll
from playmates_sim.bodies import load_robot
from playmates_sim.layout import Pose
from playmates_sim.servos.bus import VirtualBus
from playmates_sim.settings import load_setting
from playmates_sim.world import World

DT = 0.002


def write(bus, dxl_id: int, name: str, value: int) -> None:
    item = AX12A[name]
    bus.servo(dxl_id).write_block(item.address, int(value).to_bytes(item.size, "little"))


def move(world, robot, joints: dict[str, float], speed: float) -> None:
    slot = world.robots[robot]
    d = slot.model.description
    for name, q in joints.items():
        j = d.joint(name)
        write(slot.bus, j.id, "moving_speed", speed_to_units(speed))
        write(slot.bus, j.id, "goal_position", j.to_units(q))


def run(world, seconds: float):
    out = []
    for _ in range(int(round(seconds / DT))):
        out += world.step(DT)
    return out


@pytest.fixture()
def make_world():
    buses = []

    def make(setting: str, distance: float | None = None, target: str = "small-green"):
        jimmy = load_robot("jimmy")
        world = World(load_setting(setting, table=jimmy.table))
        bus = VirtualBus.for_robot(jimmy.description, emulate_timing=False)
        buses.append(bus)
        world.add_robot(jimmy, bus)
        if distance is not None:
            obj = world.layout.object(target)
            world.robots["jimmy"].body.pose = Pose(obj.x - jimmy.base_front - distance, obj.y, 0.0)
        return world

    yield make
    for bus in buses:
        bus.close()


def poke(world, speed: float):
    d = world.robots["jimmy"].model.description
    poke = d.actions["poke"]
    move(world, "jimmy", poke["ready"], 1.5)
    assert run(world, 1.0) == []  # getting ready reaches nothing
    move(world, "jimmy", {poke["joint"]: poke["sweep"][1]}, speed)
    return run(world, 2.5)


@pytest.mark.parametrize(("speed", "value"), [(1.0, "slow"), (3.0, "medium"), (6.0, "fast")])
def test_poke_speed_is_classified_from_the_shoulder(make_world, speed, value):
    world = make_world("fast-poke", distance=0.10)
    outcomes = poke(world, speed)
    assert [o.object_id for o in outcomes] == ["small-green"]
    o = outcomes[0]
    assert o.parameters == {"distance": "close", "speed": value}
    assert o.measure == pytest.approx(speed, rel=0.05)
    assert o.sound is (value == "fast")


@pytest.mark.parametrize("distance", ["close", "middle", "far"])
def test_poke_distance_is_classified_at_contact(make_world, distance):
    nominal = {"close": 0.10, "middle": 0.17, "far": 0.24}[distance]
    world = make_world("act50-obj50", distance=nominal, target="large-pink")
    outcomes = poke(world, 3.0)
    assert [(o.object_id, o.parameters["distance"]) for o in outcomes] == [("large-pink", distance)]
    assert not outcomes[0].sound  # poke sounds in act50-obj50, but large-pink is no sound-maker


@pytest.mark.parametrize(("width", "value"), [(0.04, "small"), (0.09, "medium"), (0.14, "large")])
def test_grasp_is_classified_by_the_hand_gap(make_world, width, value):
    world = make_world("act3-obj50", distance=0.10)
    d = world.robots["jimmy"].model.description
    opening = d.actions["grasp"]["open"]
    move(world, "jimmy", opening, 1.5)
    assert run(world, 1.5) == []  # opening the arms is not a poke
    roll = grasp_roll(d, width, opening)
    move(world, "jimmy", {d.arms["left"].roll: roll, d.arms["right"].roll: roll}, 1.5)
    outcomes = run(world, 1.5)
    assert len(outcomes) == 1
    o = outcomes[0]
    assert (o.action_type, o.object_id, o.parameters) == ("grasp", "small-green", {"distance": "close", "width": value})
    assert o.measure == pytest.approx(width, abs=0.01)
    assert o.sound is (value == "small")  # act3-obj50: only a small grasp from close sounds


def test_wheels_drive_the_pose_and_the_stop_decides_the_distance(make_world):
    world = make_world("act50-obj50")
    slot = world.robots["jimmy"]
    d = slot.model.description
    start = slot.body.pose
    # Both wheels forward at 30 % for 2 s: v = 0.3 * 6.18 rad/s * 0.033 m.
    for w in d.wheels:
        write(slot.bus, w.id, "cw_angle_limit", 0)
        write(slot.bus, w.id, "ccw_angle_limit", 0)
        write(slot.bus, w.id, "torque_enable", 1)
        write(slot.bus, w.id, "moving_speed", direction_bit_from_signed(w.direction * 307))
    run(world, 2.0)
    for w in d.wheels:
        write(slot.bus, w.id, "moving_speed", 0)
    run(world, 0.1)
    pose = slot.body.pose
    expected = 2.0 * 307 / 1023 * 59 * 2 * math.pi / 60 * d.wheel_radius
    assert pose.x - start.x == pytest.approx(expected, rel=0.03)
    assert abs(pose.y - start.y) < 1e-6 and abs(pose.yaw) < 1e-6


def test_sweep_far_from_every_object_reaches_nothing(make_world):
    world = make_world("fast-poke")  # at home, 0.8 m from the row of objects
    [miss] = poke(world, 6.0)
    assert (miss.reached, miss.object_id, miss.action(), miss.sound) == (False, "", "poke speed=fast", False)
    assert miss.measure == pytest.approx(6.0, rel=0.05)
