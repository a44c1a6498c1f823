"""Every ``playmates`` subcommand refuses bad input with a clear error before it starts work (issue 13).

One case (or more) per subcommand, run through ``playmates.cli.main`` in this process: the exit
status (2 for a usage error argparse finds, 1 for one the command finds), the words the error
must contain, and never a traceback. The names and numbers of a session (demo, physical) are
refused before any process starts, listing the valid choices. docs/faults.md's ``cli:`` rows
name these cases; tests/unit/test_bad_input_table.py checks that every subcommand has one.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from playmates.cli import main
from playmates.strategies import STRATEGIES
from playmates.switching import SWITCHERS

EXPERIMENTS = ["fig3", "fig4", "fig6", "fig7", "fig8", "fig9", "fig10", "fig11", "fig12", "table8", "switching",
               "table5", "ttests", "claims", "all"]

#: command words -> [(argv after them, exit status, regex the error must match)]
CASES: dict[str, list[tuple[list[str], int, str]]] = {
    "demo": [
        (["--strategy", "nosuch"], 1, r"nothing was started: --strategy 'nosuch' is neither a Table 6 strategy "
                                      r"\(random, goal-directed, .*\) nor a switcher \(switch-stale, .*switch-sides\)"),
        (["--setting", "nosuch"], 1, r"--setting 'nosuch' does not exist; the settings \(sim_bridge/worlds/\): "
                                     r"act3-obj25, act3-obj50, .*, or a setting file \(\.yaml\)"),
        (["--partner-behaviour", "nosuch"], 1, r"--partner-behaviour 'nosuch' does not exist; the partner behaviours "
                                               r"\(Table 7, and goal-only\): same-goal, .*goal-only"),
        (["--rtf", "-1"], 1, r"--rtf must be a positive number up to 1000 \(sim seconds per wall second, e\.g\. 1\.5\), "
                             r"got -1\.0"),
        (["--rtf", "0"], 1, r"--rtf must be a positive number"),
        (["--rtf", "nan"], 1, r"--rtf must be a positive number .* got nan"),
        (["--rtf", "fast"], 2, r"argument --rtf: invalid float value: 'fast'"),
        (["--timeout", "-5"], 1, r"--timeout must be a positive number \(seconds before the session gives up\), got -5\.0"),
        (["--budget", "0"], 1, r"--budget must be a whole number at least 1, got 0"),
        (["--seed", "-1"], 1, r"--seed must be a whole number 0\.\.4294967295, got -1"),
        (["--domain-id", "300"], 1, r"--domain-id must be a whole number 0\.\.232, got 300"),
        (["--strategy", "nosuch", "--rtf", "-1", "--budget", "0"], 1,
         r"--strategy 'nosuch' is neither.*; --budget must be .*; --rtf must be"),  # every problem at once
    ],
    "physical table8": [
        (["--rtf", "-1", "--out", "{tmp}/t8"], 1, r"nothing was started: --rtf must be a positive number"),
        (["--settings", "nosuch"], 2, r"argument --settings: invalid choice: 'nosuch'"),
        (["--jobs", "0", "--out", "{tmp}/t8"], 1, r"--jobs 0: give at least 1 session at a time"),
        (["--reps", "0", "--out", "{tmp}/t8"], 1, r"--reps 0: give at least 1 run per cell"),
    ],
    "physical record": [
        (["--out", "{tmp}/bag", "--strategy", "nosuch"], 1, r"--strategy 'nosuch' is neither a Table 6 strategy"),
        (["--out", "{tmp}/bag", "--budget", "-2"], 1, r"--budget must be a whole number at least 1, got -2"),
        (["--out", "{tmp}"], 1, r"exists; choose a new bag directory with --out"),
    ],
    "physical replay": [
        (["{tmp}/nosuch"], 1, r"bag .*/nosuch does not exist; record one with `playmates physical record --out BAG`"),
        (["{tmp}", "--rate", "0"], 1, r"--rate must be a positive playback speed factor, e\.g\. 5, got 0\.0"),
    ],
    "launch": [
        (["nosuch_graph"], 1, r"nosuch_graph"),
        (["sim", "--crash-loop", "0"], 2, r"argument --crash-loop: '0' is not a whole number >= 1"),
        (["sim", "--sigterm-timeout", "-1"], 2, r"argument --sigterm-timeout: '-1' is not a number of seconds >= 0"),
        (["sim", "nosuch:=1", "--dry-run"], 1, r"nosuch"),
    ],
    "sim": [
        (["--rtf", "-1", "--link-dir", "{tmp}/links"], 1, r"real-time factor -1\.0 is out of range"),
        (["--setting", "nosuch", "--link-dir", "{tmp}/links"], 1, r"nosuch"),
        (["--camera-size", "10x10"], 2, r"argument --camera-size: '10x10': width and height must lie in 16\.\.4096"),
        (["--robots", "jimmy", "jimmy", "--link-dir", "{tmp}/links"], 1, r"--robots jimmy jimmy: give each robot once"),
    ],
    "view": [
        (["--port", "70000"], 1, r"--port 70000 is not a TCP port"),
        (["--play", "{tmp}/nosuch"], 1, r"--play .*/nosuch: no such bag"),
    ],
    # The ros2-style verbs refuse as ros2 does, in its words (docs/tools.md).
    "bag record": [([], 1, r"\[ERROR\] \[ros2bag\]: Need to specify at least one option out of --all"),
                   (["-a", "-d", "-1"], 1, r"Invalid bag splitting duration given: -1 s")],
    "bag play": [(["{tmp}/nosuch"], 2, r"argument bag_path: Bag path '.*/nosuch' does not exist!")],
    "bag info": [(["{tmp}/nosuch"], 2, r"argument bag_path: Bag path '.*/nosuch' does not exist!")],
    "bag reindex": [(["{tmp}/nosuch"], 2, r"argument bag_path: Bag path '.*/nosuch' does not exist!")],
    "bag list": [(["nosuch"], 2, r"argument plugin_type: invalid choice: 'nosuch'")],
    "topic list": [(["--spin-time", "abc"], 2, r"argument --spin-time: invalid float value: 'abc'")],
    "topic info": [([], 2, r"the following arguments are required: topic")],
    "topic echo": [(["/x", "nosuch/msg/Type"], 1, r"unknown message type 'nosuch/msg/Type': the interface package "
                                                  r"'nosuch' is not installed here")],
    "topic hz": [(["/x", "--window", "many"], 2, r"argument --window/-w: value must be a positive integer")],
    "topic bw": [(["/x", "--window", "0"], 2, r"argument --window/-w: value must be a positive integer")],
    "topic delay": [(["/x", "--window", "many"], 2, r"argument --window/-w: value must be a positive integer")],
    "topic find": [(["x", "--spin-time", "abc"], 2, r"argument --spin-time: invalid float value: 'abc'")],
    "topic type": [(["/x", "--spin-time", "abc"], 2, r"argument --spin-time: invalid float value: 'abc'")],
    "topic pub": [(["/x", "std_msgs/msg/String", "{nodata: 1}"], 1,
                   r"std_msgs/msg/String has no field 'nodata'; its fields are data")],
    "node list": [(["--spin-time", "abc"], 2, r"argument --spin-time: invalid float value: 'abc'")],
    "node info": [(["/x", "--spin-time", "abc"], 2, r"argument --spin-time: invalid float value: 'abc'")],
    "param list": [(["--spin-time", "abc"], 2, r"argument --spin-time: invalid float value: 'abc'")],
    "param get": [(["/x"], 2, r"the following arguments are required: parameter_name")],
    "param set": [(["/x", "p"], 2, r"the following arguments are required: value")],
    "param delete": [(["/x"], 2, r"the following arguments are required: parameter_name")],
    "param describe": [(["/x"], 2, r"the following arguments are required: parameter_names")],
    "param dump": [([], 2, r"the following arguments are required: node_name")],
    "param load": [(["/x", "{tmp}/nosuch.yaml"], 1, r"cannot read parameter file .*/nosuch\.yaml: \[Errno 2\]")],
    "interface list": [(["--bogus"], 2, r"unrecognized arguments: --bogus")],
    "interface packages": [(["--bogus"], 2, r"unrecognized arguments: --bogus")],
    "interface package": [(["nosuch"], 1, r"Unknown package 'nosuch'")],
    "interface show": [(["nosuch/msg/X"], 1, r"Unknown package 'nosuch'")],
    "perception calibrate": [(["--colour", "pink", "--sample", "x"], 1, r"sample 'x': expected IMAGE:REGION, e\.g\. room\.png")],
    "perception check": [(["{tmp}/nosuch.png"], 1, r"nosuch\.png: no such file or directory \(give images, a directory")],
    "perception evaluate": [
        (["--frames-per-cell", "0"], 1, r"--frames-per-cell and --rattles-per-cell must be at least 1"),
        (["--tables", "nosuch", "--no-sound"], 1, r"--tables: unknown table\(s\) nosuch; known: floor, oak"),
    ],
    "perception detect": [(["{tmp}/nosuch.png"], 1, r"nosuch\.png: missing or not an image OpenCV can read")],
    "perception render": [
        (["--out", "{tmp}/r.png", "--light", "-1"], 1, r"--light -1 is out of range; use 0 \.\. 3"),
        (["--out", "{tmp}/r.png", "--neck-tilt", "nan"], 1, r"--neck-tilt nan is not a number of radians"),
    ],
    "perception snr-curve": [(["--out", "{tmp}/s.png", "--snr", "abc"], 1, r"--snr 'abc': expected start:stop:step in dB")],
    "perception devices": [(["--bogus"], 2, r"unrecognized arguments: --bogus")],
    "dynamixel scan": [(["--port", "/dev/ttyUSB_gone", "--ids", "abc"], 1, r"--ids 'abc': 'abc' is not an id or a range")],
    "dynamixel ping": [(["300"], 2, r"argument id: id 300 is out of range 0\.\.253")],
    "dynamixel read": [(["x1", "--port", "/dev/ttyUSB_gone"], 2, r"argument id: 'x1' is not a servo id")],
    "dynamixel write": [(["254", "led", "1"], 2, r"argument id: id 254 is out of range 0\.\.253 \(254 is broadcast\)")],
    "dynamixel ports": [(["--bogus"], 2, r"unrecognized arguments: --bogus")],
    **{f"experiment {name}": [(["--reps", "0", "--out", "{tmp}/x"], 2, r"argument --reps: must be at least 1, not 0")]
       for name in EXPERIMENTS},
}


def _run(capsys, words: str, argv: list[str], tmp_path: Path) -> tuple[int, str]:
    full = [*words.split(), *(a.replace("{tmp}", str(tmp_path)) for a in argv)]
    try:
        code = main(full)
    except SystemExit as exc:  # argparse's usage errors
        code = int(exc.code or 0)
    return code, capsys.readouterr().err


@pytest.mark.parametrize(("words", "case"), [(w, i) for w, cases in CASES.items() for i in range(len(cases))],
                         ids=[f"{w.replace(' ', '-')}-{i}" for w, cases in CASES.items() for i in range(len(cases))])
def test_bad_command_line_input_is_a_clear_error(capsys, tmp_path, words, case):
    argv, status, message = CASES[words][case]
    code, err = _run(capsys, words, argv, tmp_path)
    assert "Traceback" not in err
    assert code == status, err
    assert re.search(message, err), err
    assert not list(tmp_path.glob("t8")) or not any(Path(tmp_path, "t8").iterdir())  # nothing computed


def test_the_demo_lists_every_strategy_the_behaviour_takes(capsys, tmp_path):
    code, err = _run(capsys, "demo", ["--strategy", "nosuch"], tmp_path)
    assert code == 1
    fixed = err.split("neither a Table 6 strategy (", 1)[1].split(")", 1)[0].split(", ")
    switchers = err.split("nor a switcher (", 1)[1].split(")", 1)[0].split(", ")
    assert fixed == list(STRATEGIES) and switchers == list(SWITCHERS)


def test_a_refused_demo_starts_nothing_and_makes_no_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # re-read TMPDIR
    assert _run(capsys, "demo", ["--rtf", "-1"], tmp_path)[0] == 1
    assert list(tmp_path.iterdir()) == []  # no state folder, no servo-link folder


def covered() -> set[str]:
    return set(CASES)
