"""The graph description format: loading, arguments, substitution, groups, validation errors."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
import yaml

from playmates.launch import LaunchError, NodeSpec, ProcessSpec, load_graph, read_graph
from playmates.launch.graph import find_graph, format_parameter_value, parse_assignments

EXAMPLE = Path(__file__).resolve().parents[2] / "src" / "playmates" / "launch" / "examples" / "two_robots.yaml"


def write(tmp_path: Path, text: str, name: str = "graph.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def params_file(tmp_path: Path, name: str = "p.yaml") -> Path:
    path = tmp_path / name
    path.write_text("/**:\n  ros__parameters:\n    gain: 2.0\n")
    return path


def test_example_graph_expands_per_robot_with_defaults():
    graph = load_graph(EXAMPLE)
    labels = [e.label for e in graph.entries]
    assert labels == ["sim", "jimmy/camera", "jimmy/blob_detector", "jenny/camera", "jenny/blob_detector"]
    sim = graph.entries[0]
    assert isinstance(sim, ProcessSpec)
    assert sim.command == ("playmates", "sim", "--robots", "jimmy", "jenny")
    detector = graph.entries[2]
    assert isinstance(detector, NodeSpec)
    assert detector.namespace == "/jimmy" and detector.full_name == "/jimmy/blob_detector"
    assert detector.parameters[0] == EXAMPLE.with_name("example_blob_detector.params.yaml")
    # Substituted values are re-read as YAML, like launch_ros: "true" -> True, "60" -> 60; nested
    # mappings become dotted names.
    assert detector.parameters[1] == {"use_sim_time": True, "green.area_min": 60}
    assert detector.remappings == (("blobs/debug_image", "debug/blobs"),)
    assert detector.required is False and detector.respawn is True and detector.respawn_delay == 2.0


def test_arguments_override_defaults_and_conditions_drop_entries():
    graph = load_graph(EXAMPLE, ["robots:=jenny", "sim:=false", "green_area_min:=55"])
    assert [e.label for e in graph.entries] == ["jenny/camera", "jenny/blob_detector"]
    assert graph.entries[1].parameters[1]["green.area_min"] == 55
    assert graph.arguments["robots"] == "jenny"


def test_ros_args_command_line():
    node = load_graph(EXAMPLE, {"robots": "jimmy"}).entries[2]
    cmd = node.command("/usr/bin/python3")
    assert cmd[:3] == ["/usr/bin/python3", "-m", "playmates_ros.blob_detector"]
    ros = cmd[cmd.index("--ros-args") :]
    assert ros[:5] == ["--ros-args", "-r", "__node:=blob_detector", "-r", "__ns:=/jimmy"]
    assert ros[5:7] == ["--params-file", str(EXAMPLE.with_name("example_blob_detector.params.yaml"))]
    assert "use_sim_time:=true" in ros and "green.area_min:=60" in ros
    assert ros[-2:] == ["-r", "blobs/debug_image:=debug/blobs"]


def test_parameter_values_keep_their_type_on_the_command_line():
    assert format_parameter_value("true") == "'true'"  # a string stays a string
    assert format_parameter_value(True) == "true"
    assert format_parameter_value(3) == "3"
    assert format_parameter_value(2.5) == "2.5"
    assert format_parameter_value("a b: c") == "'a b: c'"
    for value in ["true", True, 3, 2.5, "hello", [1, 2], ["a", "b"], "", "x..."]:
        assert yaml.safe_load(format_parameter_value(value)) == value


def test_substitutions_nest_and_resolve_paths_env_and_escapes(tmp_path, monkeypatch):
    (tmp_path / "cfg").mkdir()
    params_file(tmp_path / "cfg", "jimmy.yaml")
    monkeypatch.setenv("PM_TEST_LEVEL", "debug")
    path = write(
        tmp_path,
        """
        arguments:
          robot: jimmy
          file: cfg/${robot}.yaml
        nodes:
          - executable: detector
            namespace: /${robot}/perception
            parameters:
              - ${file}
              - {hw: "${path:cfg/${robot}.yaml}", level: "${env:PM_TEST_LEVEL}", other: "${env:PM_UNSET_X:-none}", price: "$$5"}
        """,
    )
    node = load_graph(path, roots=[tmp_path]).entries[0]
    assert node.namespace == "/jimmy/perception"
    assert node.parameters[0] == tmp_path / "cfg" / "jimmy.yaml"
    assert node.parameters[1] == {"hw": str(tmp_path / "cfg" / "jimmy.yaml"), "level": "debug", "other": "none", "price": "$5"}


def test_nested_inline_parameters_flatten_to_dotted_names(tmp_path):
    path = write(tmp_path, "nodes:\n  - executable: n\n    parameters: [{servo: {ids: [1, 2], speed: 0.5}, name: x}]\n")
    assert load_graph(path).entries[0].parameters[0] == {"servo.ids": [1, 2], "servo.speed": 0.5, "name": "x"}


def test_nested_groups_and_absolute_namespaces(tmp_path):
    path = write(
        tmp_path,
        """
        nodes:
          - namespace: outer
            nodes:
              - for_each: {robot: [jimmy, jenny]}
                namespace: ${robot}
                nodes:
                  - executable: a
                  - {executable: b, namespace: "/global/${robot}"}
                  - {executable: c, namespace: sub}
        """,
    )
    names = [e.full_name for e in load_graph(path).entries]
    assert names == [
        "/outer/jimmy/a", "/global/jimmy/b", "/outer/jimmy/sub/c",
        "/outer/jenny/a", "/global/jenny/b", "/outer/jenny/sub/c",
    ]


def test_duplicate_nodes_after_expansion_are_refused(tmp_path):
    path = write(
        tmp_path,
        """
        nodes:
          - for_each: {robot: [jimmy, jenny]}
            nodes:
              - {executable: b, namespace: /global}
        """,
    )
    with pytest.raises(LaunchError, match=r"'/global/b' is also .*unique name or namespace"):
        load_graph(path)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("nodes:\n  - executable: n\n    paramters: []\n",
         r"nodes\[0\] \(n\): unknown key 'paramters'.*did you mean 'parameters'"),
        ("nodes: []\n", r"'nodes:' must be a non-empty list"),
        ("arguments: {}\n", r"no 'nodes:' list"),
        ("nodes:\n  - {executable: n, command: [x]}\n", r"exactly one of 'executable:'.*it has executable, command"),
        ("nodes:\n  - command: [sleep, 1]\n", r"a command entry needs a 'name:'"),
        ("nodes:\n  - executable: n\n    name: blob-detector\n", r"node name 'blob-detector' is not a valid ROS node name"),
        ("nodes:\n  - executable: n\n    namespace: /1robot\n", r"invalid token '1robot'"),
        ("nodes:\n  - executable: n\n    namespace: ${robto}\narguments: {robot: jimmy}\n",
         r"unknown argument \$\{robto\} \(did you mean 'robot'\?\)"),
        ("nodes:\n  - executable: n\n    namespace: ${robot\n", r"unclosed '\$\{'"),
        ("nodes:\n  - executable: n\n    namespace: ${env:PM_SURELY_UNSET}\n",
         r"environment variable 'PM_SURELY_UNSET' is not set"),
        ("nodes:\n  - executable: n\n    parameters: [missing.yaml]\n", r"parameters\[0\]: 'missing.yaml' not found; looked in"),
        ("nodes:\n  - executable: n\n    required: maybe\n", r"'maybe' is not a boolean"),
        ("nodes:\n  - executable: n\n    respawn: true\n    required: true\n",
         r"'respawn: true' and 'required: true' contradict"),
        ("nodes:\n  - executable: n\n  - executable: n\n", r"'/n' is also"),
        ("nodes:\n  - executable: n\n    name: a\n    name: b\n", r"line 4, column 5: duplicate key 'name'"),
        ("nodes:\n  - executable: n\n   bad indent: [\n", r"is not valid YAML"),
        ("- just a list\n", r"a graph file is a mapping"),
        ("arguments: {robot: }\nnodes:\n  - executable: n\n", r"argument 'robot' has no default; pass robot:=VALUE"),
        ("nodes:\n  - executable: n\n    remappings: [chatter]\n", r"remapping 'chatter' is not 'from:=to'"),
        ("nodes:\n  - for_each: {robot: [a], x: [b]}\n    nodes: [{executable: n}]\n", r"'for_each:' is one variable"),
        (
            "arguments:\n  role: {default: a, description: one explores, other demonstrates}\nnodes: [{executable: n}]\n",
            r"unknown key 'other demonstrates' in an argument; a comma inside a \{flow: mapping\} value splits it",
        ),
    ],
)
def test_validation_errors_name_the_place_and_the_fix(tmp_path, text, match):
    path = write(tmp_path, text)
    with pytest.raises(LaunchError, match=match) as info:
        load_graph(path)
    assert str(path) in str(info.value)


def test_parameter_file_must_be_a_ros2_parameter_file(tmp_path):
    (tmp_path / "hw.yaml").write_text("servos: {ids: [1, 2]}\n")
    path = write(tmp_path, "nodes:\n  - executable: n\n    parameters: [hw.yaml]\n")
    with pytest.raises(LaunchError, match=r"hw.yaml is not a ROS 2 parameter file .*ros__parameters"):
        load_graph(path, roots=[tmp_path])
    (tmp_path / "hw.yaml").write_text("servos: [unclosed\n")
    with pytest.raises(LaunchError, match=r"parameter file .*hw.yaml is not valid YAML"):
        load_graph(path, roots=[tmp_path])


def test_unknown_and_malformed_arguments_are_refused():
    with pytest.raises(LaunchError, match=r"no argument 'robts' \(did you mean 'robots'\?\)"):
        load_graph(EXAMPLE, ["robts:=jimmy"])
    with pytest.raises(LaunchError, match=r"'robots=jimmy' is not NAME:=VALUE"):
        parse_assignments(["robots=jimmy"])
    with pytest.raises(LaunchError, match=r"use_sim_time:='maybe' is not one of true, false"):
        load_graph(EXAMPLE, ["use_sim_time:=maybe"])


def test_missing_graph_file_and_named_lookup(tmp_path):
    with pytest.raises(LaunchError, match=r"graph file .*nope.yaml does not exist"):
        read_graph(tmp_path / "nope.yaml")
    (tmp_path / "graphs").mkdir()
    write(tmp_path / "graphs", "nodes: [{executable: n}]\n", "robot.yaml")
    assert find_graph("robot", roots=[tmp_path]) == tmp_path / "graphs" / "robot.yaml"
    with pytest.raises(LaunchError, match=r"graph 'robto' not found.*named graphs: robot"):
        find_graph("robto", roots=[tmp_path])


def test_entries_left_empty_by_conditions_is_an_error(tmp_path):
    path = write(tmp_path, 'arguments: {enabled: false}\nnodes:\n  - {executable: n, if: "${enabled}"}\n')
    with pytest.raises(LaunchError, match=r"no entry is left"):
        load_graph(path)
    assert [e.label for e in load_graph(path, ["enabled:=true"]).entries] == ["n"]
