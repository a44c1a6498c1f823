"""Bad command-line input: a clear error naming the argument and the fix, never a traceback (issue 13 item 11)."""

from __future__ import annotations

import pytest
from test_dynamixel_cli import main

from playmates_sim.servos import VirtualBus


@pytest.fixture()
def bus():
    with VirtualBus.for_robot("jimmy", emulate_timing=False) as b:
        yield b


@pytest.mark.parametrize(("ids", "message"), [
    ("abc", r"--ids 'abc': 'abc' is not an id or a range; give ids like '1-10' or '1,2,5' \(0\.\.253\)"),
    ("1-x", r"--ids '1-x': '1-x' is not an id or a range"),
    ("10-1", r"--ids '10-1': the range '10-1' runs backwards; write it low-high"),
    (",", r"--ids ',' names no id"),
    ("250-260", r"ids \[254, 255, 256, 257, 258, 259, 260\] are out of range 0\.\.253"),
])
def test_dynamixel_scan_with_bad_ids_says_what_to_write(bus, capsys, ids, message):
    assert main(["dynamixel", "scan", "--port", bus.path, "--ids", ids]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert __import__("re").search(message, err), err


@pytest.mark.parametrize(("argv", "message"), [
    (["ping", "300"], "argument id: id 300 is out of range 0..253 (254 is broadcast)"),
    (["ping", "-1"], "argument id: id -1 is out of range 0..253"),
    (["read", "x1"], "argument id: 'x1' is not a servo id (a whole number 0..253)"),
    (["write", "254", "led", "1"], "argument id: id 254 is out of range 0..253 (254 is broadcast)"),
    (["ping", "--retries", "-1", "3"], "argument --retries: -1 must be 0..10"),
])
def test_dynamixel_ids_and_retries_out_of_range_are_usage_errors(bus, capsys, argv, message):
    with pytest.raises(SystemExit) as stopped:
        main(["dynamixel", *argv, "--port", bus.path])
    assert stopped.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
