"""The ros2 launch side: graph -> launch_ros.actions.Node / ExecuteProcess keyword arguments.

launch and launch_ros are not installable from PyPI (the PyPI ``launch`` is another project), so
the pure translation is tested here and the launch file itself must at least compile and import.
"""

from __future__ import annotations

import importlib.util
import py_compile
from pathlib import Path

from playmates.launch import load_graph
from playmates_ros.launch_description import (
    declared_arguments,
    launch_entries,
    load_for_launch,
    string_parameters_yaml_would_change,
)

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "src" / "playmates" / "launch" / "examples" / "two_robots.yaml"
LAUNCH_FILE = ROOT / "ros_ws" / "src" / "playmates_ros" / "launch" / "graph.launch.py"


def test_example_graph_translates_to_launch_ros_arguments():
    entries = launch_entries(load_graph(EXAMPLE, ["robots:=jimmy"]))
    assert [(kind, kwargs["name"], required) for kind, kwargs, required in entries] == [
        ("process", "sim", True),
        ("node", "camera", True),
        ("node", "blob_detector", False),
    ]
    kind, sim, _ = entries[0]
    assert sim["cmd"] == ["playmates", "sim", "--robots", "jimmy"]
    assert sim["output"] == "screen"
    _, detector, _ = entries[2]
    assert detector == {
        "package": "playmates_ros",
        "executable": "blob_detector",
        "name": "blob_detector",
        "namespace": "/jimmy",
        "parameters": [
            str(EXAMPLE.with_name("example_blob_detector.params.yaml")),
            {"use_sim_time": True, "green.area_min": 60},
        ],
        "remappings": [("blobs/debug_image", "debug/blobs")],
        "arguments": [],
        "respawn": True,
        "respawn_delay": 2.0,
        "output": "screen",
    }


def test_launch_configurations_pick_only_declared_arguments():
    # ros2 launch hands every configuration over (graph:=..., and others'); only declared ones apply.
    graph = load_for_launch(str(EXAMPLE), {"robots": "jenny", "sim": "false", "log_level": "debug"}, None)
    assert [e.label for e in graph.entries] == ["jenny/camera", "jenny/blob_detector"]


def test_graph_arguments_become_declared_launch_arguments():
    declared = {d["name"]: d for d in declared_arguments(EXAMPLE)}
    assert declared["robots"] == {
        "name": "robots",
        "description": "the robots to start nodes for (space- or comma-separated)",
        "default_value": "jimmy jenny",
    }
    assert declared["use_sim_time"]["choices"] == ["true", "false"]
    assert declared["green_area_min"] == {"name": "green_area_min", "description": "green_area_min", "default_value": "60"}


def test_strings_that_launch_ros_would_retype_are_found():
    assert string_parameters_yaml_would_change({"a": "true", "b": "3", "c": "jimmy", "d": True, "e": "[1]"}) == [
        "a",
        "b",
        "e",
    ]


def test_launch_file_compiles_and_imports_without_ros():
    py_compile.compile(str(LAUNCH_FILE), doraise=True)
    spec = importlib.util.spec_from_file_location("graph_launch", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert callable(module.generate_launch_description)
