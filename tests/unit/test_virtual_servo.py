"""Virtual AX-12As on a real pty, with ROBOTIS's own DynamixelSDK as an independent client.

Everything here goes through bytes on a pseudo-terminal: PortHandler opens the slave like
/dev/ttyUSB0 and PacketHandler (protocol 1.0) pings, reads, writes and sync-writes.
"""

from __future__ import annotations

import math
import os
import time

import pytest
from dynamixel_sdk import (
    COMM_RX_CORRUPT,
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    GroupSyncWrite,
    PacketHandler,
    PortHandler,
    port_handler,
)

from playmates.dynamixel.control_table import MAX_SPEED_RAD_S, RAD_S_PER_SPEED_UNIT
from playmates.dynamixel.protocol import (
    ERR_ANGLE_LIMIT,
    ERR_CHECKSUM,
    ERR_INSTRUCTION,
    ERR_OVERHEATING,
    ERR_OVERLOAD,
    ERR_RANGE,
    PING,
    PacketDecoder,
    encode_instruction,
)
from playmates_sim.servos import VirtualAX12, VirtualBus


@pytest.fixture(autouse=True)
def patient_sdk(monkeypatch):
    """The SDK's reply timeout is 2 x its latency timer + 2 ms (34 ms). The servos here are a
    thread of this process, which a heavily loaded machine may not run for longer than that;
    100 ms keeps the answers what they are (an expected silence then costs 0.2 s)."""
    monkeypatch.setattr(port_handler, "LATENCY_TIMER", 100)


@pytest.fixture()
def rig():
    bus = VirtualBus([1, 2, 3], emulate_timing=False)
    port = PortHandler(bus.path)
    assert port.openPort()
    yield bus, port, PacketHandler(1.0)
    port.closePort()
    bus.close()


def settle(bus, port, ph):
    """A read round trip: every instruction sent before it has been handled."""
    ph.read1ByteTxRx(port, bus.servos[0].id, 3)


def raw(port, packet: bytes, wait: float = 0.05) -> list:
    """Send raw bytes, return the status packets that come back within ``wait`` s."""
    port.clearPort()
    port.writePort(packet)
    deadline = time.monotonic() + wait
    decoder, got = PacketDecoder(), []
    while time.monotonic() < deadline:
        got += decoder.feed(port.readPort(64))
        time.sleep(0.002)
    return got


def test_ping_and_read_give_what_a_real_ax12_gives(rig):
    bus, port, ph = rig
    assert ph.ping(port, 1) == (12, COMM_SUCCESS, 0)
    assert ph.ping(port, 9)[1] == COMM_RX_TIMEOUT
    assert ph.read1ByteTxRx(port, 2, 43) == (30, COMM_SUCCESS, 0)  # present temperature
    assert ph.read2ByteTxRx(port, 1, 8) == (1023, COMM_SUCCESS, 0)  # CCW angle limit
    assert ph.read1ByteTxRx(port, 3, 5) == (250, COMM_SUCCESS, 0)  # return delay 500 us
    data, result, error = ph.readTxRx(port, 1, 0, 50)
    assert result == COMM_SUCCESS and bytes(data) == bytes(bus.servo(1).memory)


def test_write_sync_write_and_motion_at_the_moving_speed(rig):
    bus, port, ph = rig
    assert ph.write2ByteTxRx(port, 1, 32, 200) == (COMM_SUCCESS, 0)  # moving speed
    assert ph.write2ByteTxRx(port, 1, 30, 812) == (COMM_SUCCESS, 0)  # goal: torque comes on
    assert ph.read1ByteTxRx(port, 1, 24)[0] == 1
    group = GroupSyncWrite(port, ph, 30, 4)
    for dxl_id, goal in ((2, 212), (3, 700)):
        assert group.addParam(dxl_id, [goal & 0xFF, goal >> 8, 100, 0])
    assert group.txPacket() == COMM_SUCCESS
    settle(bus, port, ph)
    assert [ph.read2ByteTxRx(port, i, 30)[0] for i in (2, 3)] == [212, 700]
    bus.step(0.5)
    speed = 200 * RAD_S_PER_SPEED_UNIT  # rad/s
    assert bus.servo(1).position == pytest.approx(0.5 * speed, rel=0.01)
    assert bus.servo(1).moving and ph.read1ByteTxRx(port, 1, 46)[0] == 1
    present_speed = ph.read2ByteTxRx(port, 1, 38)[0]
    assert present_speed == 200  # CCW, 0.111 rpm units
    assert ph.read2ByteTxRx(port, 2, 38)[0] == 1024 + 100  # CW: direction bit
    for _ in range(40):
        bus.step(0.1)
    assert [ph.read2ByteTxRx(port, i, 36)[0] for i in (1, 2, 3)] == [812, 212, 700]
    assert not bus.servo(1).moving and ph.read1ByteTxRx(port, 1, 46)[0] == 0


def test_moving_speed_zero_is_top_speed(rig):
    bus, port, ph = rig
    ph.write2ByteTxRx(port, 1, 30, 1000)
    bus.step(0.1)
    assert bus.servo(1).velocity == pytest.approx(MAX_SPEED_RAD_S, rel=0.01)


def test_error_bits_range_angle_limit_instruction_checksum(rig):
    bus, port, ph = rig
    assert ph.write2ByteTxRx(port, 1, 30, 2000) == (COMM_SUCCESS, ERR_RANGE)
    assert ph.write1ByteTxRx(port, 1, 36, 5) == (COMM_SUCCESS, ERR_RANGE)  # read-only
    assert ph.readTxRx(port, 1, 45, 10)[2] == ERR_RANGE  # past the end of the table
    ph.write2ByteTxRx(port, 1, 8, 600)  # CCW limit 600
    assert ph.write2ByteTxRx(port, 1, 30, 700) == (COMM_SUCCESS, ERR_ANGLE_LIMIT)
    assert ph.read2ByteTxRx(port, 1, 30)[0] == 600  # clamped to the limit
    (reply,) = raw(port, encode_instruction(2, 0x42))  # no such instruction
    assert reply.id == 2 and reply.code == ERR_INSTRUCTION
    (reply,) = raw(port, encode_instruction(2, 0x05))  # ACTION with nothing registered
    assert reply.code == ERR_INSTRUCTION
    bad = bytearray(encode_instruction(3, PING))
    bad[-1] ^= 0xFF
    (reply,) = raw(port, bytes(bad))
    assert reply.id == 3 and reply.code == ERR_CHECKSUM
    assert raw(port, encode_instruction(0xFE, PING)) == []  # broadcast: never a reply


def test_reg_write_waits_for_action_and_reset_restores_the_factory_table(rig):
    bus, port, ph = rig
    assert ph.regWriteTxRx(port, 1, 30, 2, [0x00, 0x03]) == (COMM_SUCCESS, 0)
    assert ph.regWriteTxRx(port, 2, 30, 2, [0x00, 0x01]) == (COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 1, 44)[0] == 1  # registered
    assert ph.read2ByteTxRx(port, 1, 30)[0] == 512  # not yet
    ph.action(port, 0xFE)
    settle(bus, port, ph)
    assert [ph.read2ByteTxRx(port, i, 30)[0] for i in (1, 2)] == [768, 256]
    assert ph.read1ByteTxRx(port, 1, 44)[0] == 0
    ph.write1ByteTxRx(port, 3, 3, 7)  # id 3 -> 7
    assert ph.ping(port, 7)[1] == COMM_SUCCESS and ph.ping(port, 3)[1] == COMM_RX_TIMEOUT
    ph.write1ByteTxRx(port, 7, 5, 0)
    assert ph.factoryReset(port, 7) == (COMM_SUCCESS, 0)
    settle(bus, port, ph)
    assert ph.read1ByteTxRx(port, 1, 3)[0] == 1  # reset servo is id 1 again
    assert bus.servos[2].get("return_delay_time") == 250


def test_status_return_level(rig):
    bus, port, ph = rig
    assert ph.write1ByteTxRx(port, 1, 16, 1) == (COMM_SUCCESS, 0)  # still answered: level was 2
    assert ph.write1ByteTxRx(port, 1, 25, 1)[0] == COMM_RX_TIMEOUT  # writes now silent
    assert ph.read1ByteTxRx(port, 1, 25)[:2] == (1, COMM_SUCCESS)  # ... but they happened
    ph.write1ByteTxOnly(port, 1, 16, 0)
    assert ph.read1ByteTxRx(port, 1, 25)[1] == COMM_RX_TIMEOUT
    assert ph.ping(port, 1)[1] in (COMM_SUCCESS, COMM_RX_TIMEOUT)  # SDK ping also reads the model
    assert [p.code for p in raw(port, encode_instruction(1, PING))] == [0]  # ping always answers


def test_wheel_mode_turns_at_the_output_fraction(rig):
    bus, port, ph = rig
    ph.write2ByteTxRx(port, 2, 6, 0)
    ph.write2ByteTxRx(port, 2, 8, 0)
    ph.write1ByteTxRx(port, 2, 24, 1)
    assert ph.write2ByteTxRx(port, 2, 32, 1024 + 512) == (COMM_SUCCESS, 0)  # CW, half power
    bus.step(0.2)
    assert bus.servo(2).wheel_mode
    assert bus.servo(2).velocity == pytest.approx(-512 / 1023 * MAX_SPEED_RAD_S, rel=0.01)
    assert ph.read2ByteTxRx(port, 2, 38)[0] == 1024 + 512
    ph.write2ByteTxRx(port, 2, 30, 100)  # goal position is ignored in wheel mode
    bus.step(0.2)
    assert bus.servo(2).velocity < 0


def test_load_and_temperature_follow_effort_and_overload_shuts_torque_off(rig):
    bus, port, ph = rig
    ph.write2ByteTxRx(port, 1, 30, 1000)
    bus.step(0.05)
    moving_load = ph.read2ByteTxRx(port, 1, 40)[0]
    assert 100 < moving_load < 1024  # CCW effort
    bus.block(1)
    ph.write2ByteTxRx(port, 1, 30, 100)
    for _ in range(10):
        bus.step(0.05)
    error = ph.read1ByteTxRx(port, 1, 24)
    assert error[0] == 0 and error[2] & ERR_OVERLOAD  # alarm shutdown: torque off
    ph.write2ByteTxRx(port, 1, 30, 400)
    assert ph.read1ByteTxRx(port, 1, 24)[0] == 0  # a goal does not turn it back on
    bus.block(1, False)
    assert ph.write1ByteTxRx(port, 1, 24, 1) == (COMM_SUCCESS, 0)  # torque enable clears the alarm
    hot = VirtualAX12(5)
    hot._set("alarm_shutdown", 0)  # no shutdown: it keeps straining
    hot._set("torque_enable", 1)
    hot.obstacle = True
    hot._set("goal_position", 900)
    for _ in range(600):
        hot.step(0.5)
    assert hot.temperature > 60  # straining heats it


def test_overheating_alarm_until_it_cools(rig):
    bus, port, ph = rig
    ph.write2ByteTxRx(port, 3, 30, 600)
    bus.overheat(3, 80.0)
    value, result, error = ph.read1ByteTxRx(port, 3, 43)
    assert (value, result) == (80, COMM_SUCCESS) and error & ERR_OVERHEATING
    assert ph.read1ByteTxRx(port, 3, 24)[0] == 0
    assert ph.write1ByteTxRx(port, 3, 24, 1)[1] & ERR_OVERHEATING
    assert ph.read1ByteTxRx(port, 3, 24)[0] == 0  # still hot: shut down again
    bus.step(60.0)
    value, _, error = ph.read1ByteTxRx(port, 3, 43)
    assert value < 70 and not error & ERR_OVERHEATING


def test_injected_reply_faults(rig):
    bus, port, ph = rig
    bus.drop_replies(1, count=1)
    assert ph.read1ByteTxRx(port, 1, 3)[1] == COMM_RX_TIMEOUT
    assert ph.read1ByteTxRx(port, 1, 3)[:2] == (1, COMM_SUCCESS)
    bus.corrupt_replies(2, count=1)
    assert ph.read1ByteTxRx(port, 2, 3)[1] == COMM_RX_CORRUPT
    assert ph.read1ByteTxRx(port, 2, 3)[:2] == (2, COMM_SUCCESS)
    bus.unplug(3)
    assert ph.ping(port, 3)[1] == COMM_RX_TIMEOUT
    bus.plug(3)
    assert ph.ping(port, 3)[1] == COMM_SUCCESS
    assert bus.counters.dropped == 1 and bus.counters.corrupted == 1


def test_a_servo_at_another_baud_rate_hears_nothing(rig):
    bus, port, ph = rig
    assert ph.write1ByteTxRx(port, 2, 4, 34) == (COMM_SUCCESS, 0)  # id 2 -> 57600 bps
    assert ph.ping(port, 2)[1] == COMM_RX_TIMEOUT
    assert port.setBaudRate(57600)
    assert ph.ping(port, 2)[1] == COMM_SUCCESS and ph.ping(port, 1)[1] == COMM_RX_TIMEOUT


def test_reply_timing_is_return_delay_plus_wire_time():
    with VirtualBus([1], emulate_timing=True) as bus:
        port = PortHandler(bus.path)
        port.openPort()
        ph = PacketHandler(1.0)
        ph.write1ByteTxRx(port, 1, 5, 250)  # 500 us
        best = min(_timed(lambda: ph.read1ByteTxRx(port, 1, 43)) for _ in range(20))
        # Never earlier than the 500 us return delay plus the 7 reply bytes at 10 us each
        # (a lower bound: machine load only makes it later).
        assert best >= 0.00057
        port.closePort()


def _timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def test_for_robot_builds_the_joint_view():
    with VirtualBus.for_robot("jenny", emulate_timing=False) as bus:
        assert sorted(s.id for s in bus.servos) == list(range(1, 11))
        home = bus.robot.poses["home"]
        positions = bus.joint_positions()
        for name, q in home.items():
            assert positions[name] == pytest.approx(q, abs=0.006)  # one position unit
        assert bus.wheel_speeds() == {"left_wheel": 0.0, "right_wheel": 0.0}
        assert os.path.exists(bus.path) and not any(bus.joint_moving().values())
        assert math.isfinite(sum(bus.joint_velocities().values()))


def test_lock_input_voltage_and_power_cycle(rig):
    bus, port, ph = rig
    ph.write1ByteTxRx(port, 1, 25, 1)  # LED on (RAM)
    assert ph.write1ByteTxRx(port, 1, 47, 1) == (COMM_SUCCESS, 0)  # lock EEPROM
    assert ph.write1ByteTxRx(port, 1, 5, 10) == (COMM_SUCCESS, ERR_RANGE)
    assert ph.write1ByteTxRx(port, 1, 47, 0) == (COMM_SUCCESS, ERR_RANGE)  # only a power cycle unlocks
    bus.set_voltage(1, 5.0)
    assert ph.read1ByteTxRx(port, 1, 42) == (50, COMM_SUCCESS, 0x01)  # input voltage error bit
    bus.set_voltage(1, 12.0)
    bus.power_cycle(1)
    assert ph.read1ByteTxRx(port, 1, 47)[0] == 0 and ph.read1ByteTxRx(port, 1, 25)[0] == 0
    assert ph.write1ByteTxRx(port, 1, 5, 10) == (COMM_SUCCESS, 0)


def test_standalone_virtual_servos_answer_on_the_printed_path():
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "playmates_sim.servos", "--robot", "jimmy"],
                            stdout=subprocess.PIPE, text=True)
    try:
        path = proc.stdout.readline().strip()
        assert path.startswith("/dev/pts/")
        port = PortHandler(path)
        assert port.openPort()
        ph = PacketHandler(1.0)
        assert ph.ping(port, 10) == (12, COMM_SUCCESS, 0)  # the right wheel of hw/jimmy.yaml
        assert ph.read1ByteTxRx(port, 11, 3)[1] == COMM_RX_TIMEOUT  # jimmy has no id 11
        port.closePort()
    finally:
        proc.terminate()
        assert proc.wait(10) == 0
