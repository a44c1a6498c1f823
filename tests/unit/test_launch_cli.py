"""``playmates launch --show-args`` / ``--dry-run`` and argument errors, in process."""

from __future__ import annotations

from pathlib import Path

from playmates.launch.__main__ import main

EXAMPLE = Path(__file__).resolve().parents[2] / "src" / "playmates" / "launch" / "examples" / "two_robots.yaml"


def test_show_args_lists_defaults_choices_and_descriptions(capsys):
    assert main([str(EXAMPLE), "--show-args"]) == 0
    out = capsys.readouterr().out
    assert ("    'robots':\n        the robots to start nodes for (space- or comma-separated)\n"
            "        (default: 'jimmy jenny')") in out
    assert "Valid choices are: true, false" in out


def test_dry_run_prints_every_command_line_with_options_between_assignments(capsys):
    assert main([str(EXAMPLE), "robots:=jenny", "--dry-run", "sim:=false"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("# two_robots: ") and "robots:=jenny" in lines[0] and "sim:=false" in lines[0]
    assert [line.split(" ")[0] for line in lines[1:]] == ["[jenny/camera]", "[jenny/blob_detector]"]
    assert lines[2].endswith("-r blobs/debug_image:=debug/blobs  # required: false, respawn")
    assert " -m playmates_ros.blob_detector --ros-args -r __node:=blob_detector -r __ns:=/jenny " in lines[2]


def test_errors_are_reported_with_exit_status_1(capsys):
    assert main([str(EXAMPLE), "robts:=x"]) == 1
    assert "playmates: error: " in capsys.readouterr().err
    assert main(["no_such_graph_anywhere"]) == 1
    assert "graph 'no_such_graph_anywhere' not found" in capsys.readouterr().err
