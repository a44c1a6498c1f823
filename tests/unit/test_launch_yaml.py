"""ROS 2 launch YAML files (``launch:``) read by ``playmates launch``: the shipped two-robot file
gives the graph's own processes, and launch's actions and substitutions mean what they mean there."""

from __future__ import annotations

from pathlib import Path

import pytest

from playmates.cli import main
from playmates.launch.errors import LaunchError
from playmates.launch.graph import NodeSpec, ProcessSpec, find_graph, load_graph

ROOT = Path(__file__).resolve().parents[2]
SIM_YAML = ROOT / "ros_ws" / "src" / "playmates_ros" / "launch" / "sim.launch.yaml"
SIM_GRAPH = ROOT / "ros_ws" / "src" / "playmates_ros" / "graphs" / "sim.yaml"


def _shape(entry):
    """What a launcher starts for an entry (where in the file it came from aside)."""
    if isinstance(entry, NodeSpec):
        return ("node", entry.full_name, entry.package, entry.executable, entry.parameters, entry.remappings,
                entry.arguments, entry.required, entry.respawn,
                (entry.respawn_delay, entry.respawn_max_retries) if entry.respawn else None)
    return ("process", entry.name, entry.command, entry.required, entry.respawn)


@pytest.mark.parametrize("arguments", [[], ["role:=partner", "robot:=jenny", "partner:=jimmy", "camera:=1",
                                            "environment:=act3-obj50"]])
def test_the_robot_launch_file_starts_what_the_robot_graph_starts(arguments):
    launch = ROOT / "ros_ws" / "src" / "playmates_ros" / "launch" / "robot.launch.yaml"
    from_yaml, from_graph = load_graph(launch, arguments), load_graph(SIM_GRAPH.with_name("robot.yaml"), arguments)
    assert [_shape(e) for e in from_yaml.entries] == [_shape(e) for e in from_graph.entries]
    camera = from_yaml.entries[0]
    assert camera.parameters[0]["device"] == ("1" if arguments else "0")  # type: str keeps the index a string


@pytest.mark.parametrize("arguments", [[], ["strategy:=blind-mimicking", "setting:=act3-obj50", "budget:=3",
                                            "fresh:=true", "learner:=jenny", "partner:=jimmy"]])
def test_the_two_robot_launch_file_starts_what_the_graph_starts(arguments):
    # ROS 2's launch format has no rclpy containers: it is the graph with a process per node.
    composition = {"hardware_container": "", "learning_container": ""}
    from_yaml = load_graph(SIM_YAML, arguments)
    from_graph = load_graph(SIM_GRAPH, [*arguments, *(f"{k}:={v}" for k, v in composition.items())])
    assert [_shape(e) for e in from_yaml.entries] == [_shape(e) for e in from_graph.entries]
    assert from_yaml.arguments == {k: v for k, v in from_graph.arguments.items() if k not in composition}
    assert len(from_yaml.entries) == 13
    behaviour = next(e for e in from_yaml.nodes if e.executable == "behaviour")
    assert isinstance(behaviour.parameters[0]["budget"], int)  # "$(var budget)" read as YAML, as launch_ros does


def test_named_launch_files_are_found_and_show_their_arguments(capsys):
    assert find_graph("sim.launch.yaml") == SIM_YAML
    assert main(["launch", "sim.launch.yaml", "--show-args"]) == 0
    out = capsys.readouterr().out
    assert "'strategy':" in out and "(default: 'stimulus-enhancement')" in out
    assert main(["launch", "sim.launch.yaml", "stratgy:=x", "--dry-run"]) == 1
    assert "no argument 'stratgy' (did you mean 'strategy'?)" in capsys.readouterr().err


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_actions_and_substitutions_mean_what_they_mean_in_ros2_launch(tmp_path, monkeypatch):
    monkeypatch.setenv("PM_ROBOT_COLOUR", "green")
    write(tmp_path, "p.yaml", "/**:\n  ros__parameters:\n    merge_gap: 0.5\n")
    write(tmp_path, "inner.launch.yaml", """
launch:
- arg: {name: who}
- arg: {name: rate, default: "2.5"}
- push-ros-namespace: {namespace: "$(var who)"}
- node: {pkg: playmates_ros, exec: blob_detector, on_exit: shutdown,
         param: [{from: p.yaml}, {name: rate, value: "$(var rate)"}, {name: label, value: "$(var who)-x"}]}
""")
    top = write(tmp_path, "top.launch.yaml", """
launch:
- arg: {name: robot, default: jimmy, choices: [{value: jimmy}, {value: jenny}]}
- arg: {name: with_sim, default: "true"}
- let: {name: colour, value: "$(env PM_ROBOT_COLOUR)"}
- executable: {name: sim, cmd: "playmates sim --robots $(var robot)", if: "$(var with_sim)", on_exit: shutdown}
- group:
    children:
    - let: {name: robot, value: scoped}
    - include:
        file: inner.launch.yaml
        arg: [{name: who, value: "$(var robot)"}]
- include:
    file: inner.launch.yaml
    arg: [{name: who, value: "$(var robot)"}, {name: rate, value: "4"}]
- node:
    pkg: playmates_ros
    exec: camera
    namespace: "$(var robot)"
    respawn: "true"
    respawn_delay: 2.0
    unless: "$(var with_sim)"
    remap: [{from: camera/image_raw, to: image}]
    param:
    - {name: device, value: "$(env PM_NO_SUCH_VAR 0)"}
    - {name: colour, value: "$(var colour)"}
    - {name: share, value: "$(find-pkg-share playmates_ros)/hw"}
""")
    graph = load_graph(top)
    assert [e.label for e in graph.entries] == ["sim", "scoped/blob_detector", "jimmy/blob_detector"]
    sim, scoped, plain = graph.entries
    assert isinstance(sim, ProcessSpec) and sim.command == ("playmates", "sim", "--robots", "jimmy") and sim.required
    assert scoped.parameters == (tmp_path / "p.yaml", {"rate": 2.5, "label": "scoped-x"})  # let stayed in its group
    assert plain.parameters[1] == {"rate": 4, "label": "jimmy-x"}
    camera = load_graph(top, ["with_sim:=false", "robot:=jenny"]).entries[-1]
    assert camera.full_name == "/jenny/camera" and camera.respawn and not camera.required
    assert camera.remappings == (("camera/image_raw", "image"),) and camera.respawn_delay == 2.0
    params = camera.parameters[0]
    assert params["device"] == 0 and params["colour"] == "green"
    assert Path(params["share"]) == ROOT / "ros_ws" / "src" / "playmates_ros" / "hw"
    with pytest.raises(LaunchError, match=r"robot:='nobody' is not one of jimmy, jenny"):
        load_graph(top, ["robot:=nobody"])


@pytest.mark.parametrize("body, message", [
    ("- node: {pkg: playmates_ros, exec: camera, parm: []}", r"unknown attribute 'parm' of 'node' \(did you mean 'param'\?\)"),
    ("- nodes: {pkg: playmates_ros}", r"unknown action 'nodes' \(did you mean 'node'\?\)"),
    ("- node: {pkg: playmates_ros, exec: camera, name: \"$(var nme)\"}", r"\$\(var nme\) is not set"),
    ("- node: {pkg: playmates_ros, exec: camera, name: \"$(eval 1+1)\"}", r"unknown substitution \$\(eval \.\.\.\)"),
    ("- node: {pkg: playmates_ros, exec: camera, name: \"$(env PM_UNSET_FOR_SURE)\"}", r"'PM_UNSET_FOR_SURE' is not set"),
    ("- include: {file: missing.launch.yaml}", r"included file .*missing.launch.yaml does not exist"),
    ("- executable: {cmd: x, respawn: 'true', on_exit: shutdown}", r"'respawn: true' and 'on_exit: shutdown' contradict"),
    ("- node: {pkg: playmates_ros, exec: x, param: [{name: n, value: abc, type: int}]}", r"'abc' is not of type int"),
    ("- node: {pkg: playmates_ros, exec: x, param: [{name: n, value: 1, type: number}]}", r"type 'number' is not one of"),
    ("- node: {pkg: nowhere_pkg, exec: x, param: [{from: \"$(find-pkg-share nowhere_pkg)/p.yaml\"}]}",
     r"package 'nowhere_pkg' not found"),
])
def test_a_mistake_is_named_before_anything_starts(tmp_path, body, message):
    path = write(tmp_path, "bad.launch.yaml", "launch:\n" + body + "\n")
    with pytest.raises(LaunchError, match=message):
        load_graph(path)
