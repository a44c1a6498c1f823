"""The topic tools' argument handling and error messages (bad input is refused before joining the graph)."""

from __future__ import annotations

import pytest

from playmates.cli import main


def test_bad_type_and_bad_field_are_named(capsys):
    assert main(["topic", "pub", "-1", "/x", "std_msgs/msg/Nope", "{}"]) == 1
    assert "unknown message type 'std_msgs/msg/Nope'" in capsys.readouterr().err
    assert main(["topic", "pub", "-1", "/x", "geometry_msgs/msg/Twist", "{linear: {q: 1}}"]) == 1
    assert "geometry_msgs/msg/Twist.linear has no field 'q'" in capsys.readouterr().err
    assert main(["topic", "pub", "-1", "/x", "std_msgs/msg/String", "{data: [oops"]) == 1
    assert "not valid YAML" in capsys.readouterr().err


def test_help_answers(capsys):
    with pytest.raises(SystemExit):
        main(["topic", "echo", "--help"])
    out = capsys.readouterr().out
    assert "--once" in out and "--qos-reliability" in out and "Type of the ROS message" in out
