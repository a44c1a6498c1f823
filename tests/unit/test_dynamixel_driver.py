"""The robot driver against virtual AX-12As through a real pseudo-terminal.

Sim time drives both sides: each cycle steps the virtual servos by ``DT`` and ticks the driver
at the new time, as the node and the simulated world do.
"""

from __future__ import annotations

import copy
import os

import pytest
import yaml

from playmates.dynamixel import DynamixelError, RobotDriver, load_robot
from playmates.dynamixel.driver import DONE, FAILED, STARTED
from playmates.dynamixel.kinematics import hand_gap
from playmates.dynamixel.port import open_port
from playmates.dynamixel.robot import parse_robot
from playmates_sim.servos import VirtualBus

DT = 0.02


def describe(**faults):
    robot = load_robot("jimmy")
    raw = copy.deepcopy(robot.raw)
    # A pty has no FTDI latency timer; 4 ms (a 10 ms reply timeout) absorbs a loaded machine.
    raw["bus"]["latency_ms"] = 4.0
    raw["faults"].update(faults)
    return parse_robot(raw, robot.path)


class Rig:
    def __init__(self, robot, emulate_timing=False):
        self.robot = robot
        self.bus = VirtualBus.for_robot(robot, emulate_timing=emulate_timing)
        self.driver = RobotDriver.open(robot, self.bus.path)
        self.now = 0.0
        self.events = []
        self.trace = []  # (time, joint positions, joint velocities) of the virtual servos

    def run(self, seconds, until=None, dt=DT):
        for _ in range(int(round(seconds / dt))):
            self.bus.step(dt)
            self.now += dt
            self.driver.tick(self.now)
            self.events += self.driver.pop_events()
            self.trace.append((self.now, self.bus.joint_positions(), self.bus.joint_velocities()))
            if until and until():
                return

    def states(self, request_id):
        return [(e.state, e.reason) for e in self.events if e.id == request_id]

    def finished(self, request_id):
        return lambda: any(e.id == request_id and e.state in (DONE, FAILED) for e in self.events)

    def close(self):
        self.driver.close()
        self.bus.close()


@pytest.fixture()
def rig():
    r = Rig(describe(cooldown=0.2))
    assert r.driver.start() == []
    yield r
    r.close()


def test_scan_reports_missing_servos_and_configure_writes_the_settings():
    robot = describe()
    bus = VirtualBus.for_robot(robot, emulate_timing=False)
    bus.unplug(6)
    driver = RobotDriver.open(robot, bus.path)
    try:
        assert driver.start() == ["right_elbow"]
        left = bus.servo(1)
        assert left.get("return_delay_time") == 50 and left.get("torque_enable") == 1
        assert (left.get("cw_angle_limit"), left.get("ccw_angle_limit")) == robot.joint("left_shoulder_pitch").limit_units()
        assert left.get("torque_limit") == round(0.85 * 1023)
        assert bus.servo(9).wheel_mode and bus.servo(10).wheel_mode
        diag = {d.name.split("/")[-1]: d for d in driver.diagnostics()}
        assert diag["right_elbow"].level == 2 and "not answering" in diag["right_elbow"].message
        assert diag["left_elbow"].level == 0
    finally:
        driver.close()
        bus.close()


def test_joint_moves_and_joint_state(rig):
    rig.driver.request(1, "neck", angle=0.4)
    rig.driver.request(2, "torso", angle=-0.7)  # supersedes the neck before it starts
    rig.run(3.0, until=rig.finished(2))
    assert rig.states(1) == [(FAILED, "superseded by action 2")]
    assert [s for s, _ in rig.states(2)] == [STARTED, DONE]
    assert rig.bus.joint_positions()["torso_yaw"] == pytest.approx(-0.7, abs=0.01)
    peak = max(abs(v["torso_yaw"]) for _, _, v in rig.trace)
    assert peak == pytest.approx(1.0, rel=0.05)  # actions.torso.speed
    names, positions, velocities, efforts = rig.driver.joint_state()
    assert "neck_tilt" in names and "left_wheel" in names and len(names) == 10
    assert positions[names.index("torso_yaw")] == pytest.approx(-0.7, abs=0.01)
    assert len(velocities) == len(efforts) == 10


def test_impossible_actions_fail_with_the_reason(rig):
    rig.driver.request(1, "neck", angle=2.0)
    rig.driver.request(2, "poke", "very-fast")
    rig.driver.request(3, "dance")
    reasons = {e.id: e.reason for e in rig.driver.pop_events()}
    assert "outside neck_tilt's limits" in reasons[1]
    assert "'very-fast'" in reasons[2] and "slow, medium, fast" in reasons[2]
    assert "unknown primitive 'dance'" in reasons[3]


@pytest.mark.parametrize("speed", ["slow", "medium", "fast"])
def test_poke_swings_the_shoulder_at_the_nominal_speed(rig, speed):
    rig.driver.request(7, "poke", speed)
    rig.run(8.0, until=rig.finished(7))
    assert [s for s, _ in rig.states(7)] == [STARTED, DONE]
    nominal = rig.robot.action_value("poke", speed)
    joint = rig.robot.actions["poke"]["joint"]
    peak = max(abs(v[joint]) for _, _, v in rig.trace)
    assert peak == pytest.approx(nominal, rel=0.05)
    reached = max(p[joint] for _, p, _ in rig.trace)
    assert reached == pytest.approx(rig.robot.actions["poke"]["sweep"][1], abs=0.02)
    home = rig.robot.poses["home"]
    assert rig.bus.joint_positions()[joint] == pytest.approx(home[joint], abs=0.02)


@pytest.mark.parametrize("width", ["small", "medium", "large"])
def test_grasp_closes_the_hands_to_the_nominal_gap(rig, width):
    rig.driver.request(8, "grasp", width)
    rig.run(10.0, until=rig.finished(8))
    assert [s for s, _ in rig.states(8)] == [STARTED, DONE]
    gaps = [hand_gap(rig.robot, p) for _, p, _ in rig.trace]
    assert min(gaps) == pytest.approx(rig.robot.action_value("grasp", width), abs=0.005)


def test_wheels_follow_cmd_vel_odometry_integrates_and_the_timeout_stops_them(rig):
    rig.driver.set_twist(0.1, 0.0, rig.now)
    rig.run(0.4)
    speeds = rig.bus.wheel_speeds()
    assert speeds["left_wheel"] == pytest.approx(0.1 / 0.033, rel=0.02)
    assert speeds["right_wheel"] == pytest.approx(speeds["left_wheel"], rel=0.01)
    assert rig.bus.servo(10).velocity < 0  # mirrored wheel turns CW to drive forward
    rig.run(1.0)  # no fresh cmd_vel: stopped after 0.5 s
    assert rig.bus.wheel_speeds() == {"left_wheel": 0.0, "right_wheel": 0.0}
    assert rig.driver.timed_out_twists == 1
    assert rig.driver.odometry.x == pytest.approx(0.1 * 0.5, abs=0.005)
    for _ in range(50):  # turn on the spot for 1 s at 1 rad/s, refreshing cmd_vel
        rig.driver.set_twist(0.0, 1.0, rig.now)
        rig.run(DT)
    assert rig.driver.odometry.yaw == pytest.approx(1.0, abs=0.05)
    assert rig.driver.odometry.angular == pytest.approx(1.0, rel=0.02)


def test_lost_and_corrupted_replies_are_retried_and_counted(rig):
    rig.bus.drop_replies(3, count=2)
    rig.bus.corrupt_replies(4, count=1)
    rig.run(0.1)
    stats3, stats4 = rig.driver.bus.stat(3), rig.driver.bus.stat(4)
    # At least the injected ones: on a loaded machine a reply can also come late by itself.
    assert stats3.timeouts >= 2 and stats3.failures == 0 and stats3.retries >= 2
    assert stats4.corrupt >= 1 and stats4.failures == 0
    diag = {d.name.split("/")[-1]: d for d in rig.driver.diagnostics()}
    assert diag["left_shoulder_roll"].values["timeouts"] == str(stats3.timeouts)
    assert diag["right_shoulder_roll"].values["corrupt_replies"] == str(stats4.corrupt)
    assert all(d.level < 2 for d in diag.values())


def test_a_servo_that_stops_answering_is_reported_and_the_rest_keeps_working(rig):
    rig.bus.unplug(5)  # left_elbow
    rig.driver.request(1, "neck", angle=-0.3)  # from home (0.3, looking down) to looking up
    rig.run(3.0, until=rig.finished(1))
    assert [s for s, _ in rig.states(1)] == [STARTED, DONE]
    diag = {d.name.split("/")[-1]: d for d in rig.driver.diagnostics()}
    assert diag["left_elbow"].level == 2 and "not answering" in diag["left_elbow"].message
    assert rig.driver.bus.stat(5).failures == rig.robot.faults["unresponsive_after"]  # then skipped
    rig.driver.request(2, "grasp", "small")
    rig.run(0.1)
    assert rig.states(2) == [(FAILED, "servo left_elbow (id 5) is not answering")]
    rig.bus.plug(5)
    rig.run(2.5)  # re-probed within reprobe_interval, reconfigured
    assert rig.driver.servos["left_elbow"].present
    rig.driver.request(3, "home")
    rig.run(4.0, until=rig.finished(3))
    assert [s for s, _ in rig.states(3)] == [STARTED, DONE]


def test_an_action_pings_a_missing_servo_first_and_runs_if_it_answers_again(rig):
    # A servo that missed a burst of replies (a stalled host, a glitch) is not written off for a
    # whole reprobe interval: the next action that needs it asks it first.
    rig.bus.unplug(8)  # neck_tilt
    rig.run(0.3)
    assert not rig.driver.servos["neck_tilt"].present
    rig.driver.request(1, "neck", angle=0.0)
    rig.run(0.1)
    assert rig.states(1) == [(FAILED, "servo neck_tilt (id 8) is not answering")]  # really gone
    rig.bus.plug(8)
    rig.driver.request(2, "neck", angle=0.0)  # well within reprobe_interval of the last ping
    rig.run(3.0, until=rig.finished(2))
    assert [s for s, _ in rig.states(2)] == [STARTED, DONE]
    assert rig.driver.servos["neck_tilt"].present


def test_overload_stops_the_motion_and_reenable_recovers(rig):
    rig.driver.request(1, "poke", "slow")
    rig.run(1.0)
    rig.bus.block(2)  # right_shoulder_pitch hits something
    rig.run(2.0, until=rig.finished(1))
    (failed,) = [r for s, r in rig.states(1) if s == FAILED]
    assert failed == "overload alarm on right_shoulder_pitch (id 2)"
    others = rig.bus.joint_velocities()
    rig.run(0.1)
    assert not any(rig.bus.joint_moving().values())  # everything holds
    assert all(v == 0 for v in rig.bus.wheel_speeds().values()) and others
    diag = {d.name.split("/")[-1]: d for d in rig.driver.diagnostics()}
    assert diag["right_shoulder_pitch"].level == 2 and "overload" in diag["right_shoulder_pitch"].message
    rig.bus.block(2, False)
    rig.run(0.5)  # cooldown 0.2 s
    assert rig.bus.servo(2).torque_enabled and rig.driver.servos["right_shoulder_pitch"].recoveries == 1
    rig.driver.request(2, "poke", "fast")
    rig.run(6.0, until=rig.finished(2))
    assert [s for s, _ in rig.states(2)] == [STARTED, DONE]


def test_overheating_waits_until_cooled_and_recoveries_are_bounded():
    r = Rig(describe(cooldown=0.2, max_recoveries=1))
    try:
        r.driver.start()
        r.bus.overheat(8, 85.0)
        r.driver.request(1, "neck", angle=-0.3)
        r.run(0.2)
        assert any(s == FAILED and "overheating alarm on neck_tilt" in why for s, why in r.states(1))
        r.run(5.0)
        assert not r.bus.servo(8).torque_enabled  # still above 70 C: stays off
        r.run(40.0, dt=0.2)
        assert r.bus.servo(8).temperature < 70 and r.bus.servo(8).torque_enabled
        r.bus.overheat(8, 85.0)
        r.run(60.0, dt=0.2)
        assert not r.bus.servo(8).torque_enabled  # max_recoveries 1: gave up
        diag = {d.name.split("/")[-1]: d for d in r.driver.diagnostics()}
        assert "gave up after 1 recoveries" in diag["neck_tilt"].message
        r.driver.request(2, "home")  # the operator's reset
        r.run(4.0, until=r.finished(2))
        assert [s for s, _ in r.states(2)] == [STARTED, DONE], r.states(2)
        assert r.bus.servo(8).torque_enabled
    finally:
        r.close()


def test_stay_off_policy_keeps_torque_off():
    r = Rig(describe(recovery="stay_off", cooldown=0.1))
    try:
        r.driver.start()
        r.driver.request(1, "torso", angle=1.0)
        r.run(0.2)
        r.bus.block(7)
        r.run(1.0)
        r.bus.block(7, False)
        r.run(2.0)
        assert not r.bus.servo(7).torque_enabled
        assert any(s == FAILED and "overload" in why for s, why in r.states(1))
    finally:
        r.close()


def test_with_timing_emulated_the_driver_still_works():
    r = Rig(describe(), emulate_timing=True)
    try:
        assert r.driver.start() == []
        r.driver.request(1, "neck", angle=-0.5)
        r.run(3.0, until=r.finished(1))
        assert [s for s, _ in r.states(1)] == [STARTED, DONE]
    finally:
        r.close()


def test_missing_device_lists_the_serial_devices_present():
    with pytest.raises(DynamixelError, match="does not exist; serial devices present"):
        open_port("/dev/ttyUSB_not_there", 1_000_000)


def test_permission_error_says_to_join_dialout():
    """Open a pty we may not open: a forked child drops to an unprivileged user first."""
    import pwd

    nobody = pwd.getpwnam("nobody")
    bus = VirtualBus([1])
    read_end, write_end = os.pipe()
    try:
        os.chmod(bus.path, 0o600)
        pid = os.fork()
        if pid == 0:  # the child: never returns into pytest
            message = "opened"
            try:
                os.setgroups([])
                os.setgid(nobody.pw_gid)
                os.setuid(nobody.pw_uid)
                open_port(bus.path, 1_000_000)
            except DynamixelError as exc:
                message = str(exc)
            except BaseException as exc:  # noqa: BLE001 - report anything to the parent
                message = f"unexpected {exc!r}"
            os.write(write_end, message.encode())
            os._exit(0)
        os.close(write_end)
        write_end = -1
        os.waitpid(pid, 0)
        message = os.read(read_end, 4096).decode()
        assert message.startswith(f"no permission to open {bus.path}")
        assert "'dialout' group" in message and "usermod -aG dialout" in message
    finally:
        os.close(read_end)
        if write_end >= 0:
            os.close(write_end)
        bus.close()


def test_robot_description_errors_name_every_problem(tmp_path):
    raw = yaml.safe_load(load_robot("jimmy").path.read_text())
    raw["joints"][7]["name"] = "neck"
    raw["joints"][1]["id"] = 1
    raw["wheels"]["radius"] = -1
    raw["actions"]["poke"]["sweep"] = [-0.4, 3.0]
    raw["faults"]["recovery"] = "pray"
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(DynamixelError) as info:
        load_robot(path)
    text = str(info.value)
    for expected in ("id 1 is also left_shoulder_pitch", "no joint named 'neck_tilt'", "wheels.radius: -1 must be positive",
                     "actions.poke.sweep", "faults.recovery: 'pray'"):
        assert expected in text
    raw = yaml.safe_load(load_robot("jimmy").path.read_text())
    raw["actions"]["grasp"]["width"]["huge"] = 0.5
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(DynamixelError, match=r"actions.grasp.width.huge: grasp width 0.500 m is out of reach"):
        load_robot(path)
    with pytest.raises(DynamixelError, match="robots in .*jenny.*jimmy"):
        load_robot("bob")


def test_low_voltage_is_a_warning_and_a_power_cycled_servo_is_reconfigured(rig):
    rig.bus.set_voltage(3, 5.5)
    rig.run(0.1)
    diag = {d.name.split("/")[-1]: d for d in rig.driver.diagnostics()}
    assert diag["left_shoulder_roll"].level == 1 and diag["left_shoulder_roll"].message == "reports input_voltage"
    assert diag["left_shoulder_roll"].values["voltage_v"] == "5.5"
    rig.bus.set_voltage(3, 12.0)
    rig.bus.power_cycle(9)  # left wheel browns out: factory RAM, torque off
    assert not rig.bus.servo(9).torque_enabled
    rig.run(0.5)  # every servo's torque is looked at within 10 cycles
    assert rig.bus.servo(9).torque_enabled and rig.bus.servo(9).wheel_mode
    rig.driver.set_twist(0.05, 0.0, rig.now)
    rig.run(0.1)
    assert rig.bus.wheel_speeds()["left_wheel"] == pytest.approx(0.05 / 0.033, rel=0.02)


def test_status_return_level_one_configuration():
    robot = load_robot("jimmy")
    raw = copy.deepcopy(robot.raw)
    raw["bus"]["status_return_level"] = 1
    r = Rig(parse_robot(raw, robot.path))
    try:
        assert r.driver.start() == []
        assert r.bus.servo(4).status_return_level == 1 and 4 in r.driver.bus.silent_writes
        r.driver.request(1, "torso", angle=0.5)
        r.run(3.0, until=r.finished(1))
        assert [s for s, _ in r.states(1)] == [STARTED, DONE]
        before = r.driver.bus.stat(4).transactions
        r.driver.bus.write(4, "led", 1)  # sent, no reply awaited
        assert r.driver.bus.stat(4).transactions == before and r.driver.bus.read_item(4, "led") == 1
        r.driver.close()
        again = RobotDriver.open(r.robot, r.bus.path)  # a restart finds them at level 1 already
        assert again.start() == [] and 4 in again.bus.silent_writes
        again.close()
    finally:
        r.bus.close()


def test_a_missing_wheel_stops_the_other_instead_of_spinning_the_robot(rig):
    rig.bus.unplug(10)  # right wheel
    rig.driver.set_twist(0.1, 0.0, rig.now)
    for _ in range(40):
        rig.driver.set_twist(0.1, 0.0, rig.now)
        rig.run(DT)
    assert not rig.driver.servos["right_wheel"].present
    assert rig.bus.wheel_speeds()["left_wheel"] == 0.0 and rig.driver.refused_twists > 0
    assert rig.driver.odometry.yaw == pytest.approx(0.0, abs=0.02)
    rig.bus.plug(10)
    for _ in range(150):  # back within the re-probe interval (2 s), then both drive again
        rig.driver.set_twist(0.1, 0.0, rig.now)
        rig.run(DT)
    speeds = rig.bus.wheel_speeds()
    assert speeds["left_wheel"] == pytest.approx(speeds["right_wheel"], rel=0.01) and speeds["left_wheel"] > 2.5


def test_a_port_whose_other_end_is_gone_fails_as_a_bus_error_and_close_still_returns():
    # The sim stopped first (or the adapter was pulled): the pty's other end is gone.
    robot = describe()
    bus = VirtualBus.for_robot(robot, emulate_timing=False)
    driver = RobotDriver.open(robot, bus.path)
    assert driver.start() == []
    bus.close()
    with pytest.raises(DynamixelError, match="failed"):
        driver.bus.sync_write("moving_speed", {9: 0, 10: 0})
    for step in range(1, 6):
        driver.tick(step * 0.05)  # no exception: each servo's reads fail as bus errors
    assert not any(s.present for s in driver.servos.values())  # all reported missing
    driver.close()  # stops the wheels if it can; no termios.error out of it
