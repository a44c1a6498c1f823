"""``playmates dynamixel`` against virtual servos on a pty."""

from __future__ import annotations

import argparse
import sys

import pytest

from playmates.dynamixel.cli import register
from playmates.errors import PlaymatesError
from playmates_sim.servos import VirtualBus


def main(argv):
    """``playmates`` with only this subcommand (the other modules are not under test here)."""
    parser = argparse.ArgumentParser(prog="playmates")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except PlaymatesError as exc:  # as playmates.cli.main reports it
        print(f"playmates: error: {exc}", file=sys.stderr)
        return 1


@pytest.fixture()
def bus():
    with VirtualBus.for_robot("jimmy", emulate_timing=False) as b:
        yield b


def test_scan_names_the_servos_and_reports_the_missing(bus, capsys):
    bus.unplug(4)
    assert main(["dynamixel", "scan", "--robot", "jimmy", "--port", bus.path]) == 1
    out = capsys.readouterr().out
    assert "id   8  AX-12A    1000000 bps  neck_tilt" in out and "9 of 10 ids answered" in out
    assert "missing: right_shoulder_roll (id 4)" in out


def test_ping_read_write(bus, capsys):
    assert main(["dynamixel", "ping", "--port", bus.path, "3"]) == 0
    assert "model number 12" in capsys.readouterr().out
    assert main(["dynamixel", "write", "--port", bus.path, "3", "return_delay_time", "10"]) == 0
    assert main(["dynamixel", "read", "--port", bus.path, "3", "return_delay_time", "baud_rate"]) == 0
    out = capsys.readouterr().out
    assert "return_delay_time        10" in out and "(1000000 bps)" in out
    assert main(["dynamixel", "write", "--port", bus.path, "3", "goal_position", "5000"]) == 1
    assert "goal_position = 5000 is out of range 0..1023" in capsys.readouterr().err


def test_a_missing_servo_and_a_missing_port_are_errors_that_say_why(bus, capsys):
    assert main(["dynamixel", "ping", "--port", bus.path, "--retries", "0", "42"]) == 1
    assert "servo id 42: ping failed after 1 attempt(s): There is no status packet!" in capsys.readouterr().err
    assert main(["dynamixel", "scan", "--port", "/dev/ttyUSB_none"]) == 1
    assert "serial devices present" in capsys.readouterr().err


def test_scan_finds_servos_at_another_baud_rate(bus, capsys):
    bus.servo(7).memory[4] = 34  # torso_yaw set to 57600 bps (register 34)
    assert main(["dynamixel", "scan", "--robot", "jimmy", "--port", bus.path, "--baud", "1000000,57600"]) == 0
    out = capsys.readouterr().out
    assert "9 of 10 ids answered" in out and "id   7  AX-12A      57143 bps" not in out
    assert "id   7  AX-12A      57600 bps  torso_yaw" in out
