"""Parameters, remaps and namespaces from a node process's real command line (ROS 2 syntax)."""

from __future__ import annotations

import json

from support.processes import TopicListener, start_demo, start_tool


def _params(proc):
    line = proc.wait_for_line(r'^\{"fqn"', timeout=30)
    return json.loads(line)


def test_command_line_overrides_are_typed_like_rcl():
    with start_demo(
        "params", "-p", "name:=jenny", "-p", "rate:=2.5", "-p", "count:=5", "-p", "enabled:=true",
        "-p", "gains:=[0.5, 1.5]", "-p", "colours:=[pink, green]", "-p", "frozen:=8",
        "-p", "other_node:count:=99",
    ) as proc:
        got = _params(proc)
    p = got["params"]
    assert got["fqn"] == "/params_probe"
    assert (p["name"], p["rate"], p["count"], p["enabled"]) == ("jenny", 2.5, 5, True)
    assert (p["gains"], p["colours"]) == ([0.5, 1.5], ["pink", "green"])
    assert p["frozen"] == 8  # read-only parameters still take their start-up override
    assert p["limits.max_speed"] == 2.0 and p["use_sim_time"] is False


def test_params_file_with_namespace_wildcards_and_cli_precedence(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text(
        "/**:\n  ros__parameters:\n    count: 9\n    name: everyone\n"
        "/jimmy/params_probe:\n  ros__parameters:\n    name: jimmy-file\n    limits:\n      max_speed: 3.5\n"
        "/jenny/params_probe:\n  ros__parameters:\n    name: not-me\n"
    )
    with start_demo("params", "-r", "__ns:=/jimmy", "--params-file", str(path), "-p", "count:=4") as proc:
        got = _params(proc)
    p = got["params"]
    assert got["fqn"] == "/jimmy/params_probe"
    assert p["name"] == "jimmy-file"  # the node's own section beats /**
    assert p["limits.max_speed"] == 3.5  # nested keys become dotted names
    assert p["count"] == 4  # -p after the file wins


def test_wrong_type_names_the_parameter_and_the_fix():
    with start_demo("params", "-p", "rate:=10") as proc:
        assert proc.wait_exit(30) == 1
    assert "'rate'" in proc.output and "DOUBLE" in proc.output and "10.0" in proc.output


def test_unreadable_and_malformed_params_files_are_named(tmp_path):
    with start_demo("params", "--params-file", str(tmp_path / "missing.yaml")) as proc:
        assert proc.wait_exit(30) == 1
    assert "missing.yaml" in proc.output and "--params-file" in proc.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("params_probe:\n  ros__parameters: [1, 2\n")
    with start_demo("params", "--params-file", str(bad)) as proc:
        assert proc.wait_exit(30) == 1
    assert "bad.yaml" in proc.output and "not valid YAML" in proc.output


def test_topic_remap_node_rename_and_namespace():
    with start_demo("talker", "-r", "__ns:=/jenny", "-r", "__node:=speaker", "-r", "chatter:=voice",
                    "-r", "listener:voice:=/nowhere", "-p", "rate:=20.0") as talker:
        with TopicListener("/jenny/voice", "std_msgs/msg/String") as sub:
            sub.wait_for_publishers(1)
            sub.wait_for(2)
        with start_tool("node", "list") as nodes:
            assert nodes.wait_exit(30) == 0
    assert "/jenny/speaker" in nodes.stdout_lines
    assert "[jenny.speaker]" in talker.output  # the logger name follows namespace and name
