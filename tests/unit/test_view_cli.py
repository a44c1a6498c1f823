"""Bad options of ``playmates view`` and ``playmates demo`` are refused by name, before anything starts."""

from __future__ import annotations

import time

import pytest

from playmates.cli import main


@pytest.mark.parametrize("argv, message", [
    (["view", "--robots", "jimmy", "9lives"], "robot '9lives' is not a ROS 2 namespace name"),
    (["view", "--port", "70000"], "--port 70000 is not a TCP port"),
    (["view", "--domain-id", "300"], "--domain-id 300 is outside ROS 2's 0-232"),
    (["view", "--image-rate", "0"], "--image-rate must be positive"),
    (["view", "--play", "/nonexistent/bag"], "--play /nonexistent/bag: no such bag"),
    (["view", "--robots", "jimmy", "jimmy"], "robot names repeat"),
    (["demo", "--strategy", "switch-sometimes"], "neither a Table 6 strategy"),
    (["demo", "--strategy", "switch-sides", "--batch", "0"], "--batch must be at least 1"),
    (["demo", "--view", "--view-port", "-1"], "--view-port -1 is not a TCP port"),
])
def test_bad_options_say_what_to_give(argv, message, capsys, tmp_path):
    started = time.monotonic()
    assert main([*argv, *(["--state-dir", str(tmp_path)] if argv[0] == "demo" else [])]) == 1
    err = capsys.readouterr().err
    assert message in err, err
    assert time.monotonic() - started < 10, "refused before starting the graph or the view"
    assert not list(tmp_path.iterdir()), "nothing was started"


def test_the_demo_names_the_switchers_in_its_help(capsys):
    with pytest.raises(SystemExit):
        main(["demo", "--help"])
    out = capsys.readouterr().out
    assert "switch-sides" in out and "--view" in out
