"""Graph descriptions for ``ros2 launch``: the same YAML the pure-pip launcher reads.

:func:`launch_entries` is a pure function (graph -> keyword arguments of
``launch_ros.actions.Node`` / ``launch.actions.ExecuteProcess``), so it is tested where launch
is not installed; :func:`generate_graph_launch_description` builds the real actions and is what
the launch files in ``launch/`` call::

    ros2 launch playmates_ros graph.launch.py graph:=robot robot:=jimmy
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml

from playmates.launch.graph import (
    Graph,
    NodeSpec,
    ProcessSpec,
    default_roots,
    find_graph,
    load_graph,
    read_graph,
)

PACKAGE = "playmates_ros"


def node_arguments(spec: NodeSpec) -> dict[str, Any]:
    """Keyword arguments of ``launch_ros.actions.Node`` for one node entry."""
    kwargs: dict[str, Any] = {
        "package": spec.package,
        "executable": spec.executable,
        "name": spec.name,
        "namespace": spec.namespace,
        "parameters": [str(p) if isinstance(p, Path) else dict(p) for p in spec.parameters],
        "remappings": list(spec.remappings),
        "arguments": list(spec.arguments),
        "respawn": spec.respawn,
        "respawn_delay": spec.respawn_delay,
        "output": "screen",
    }
    if spec.env:
        kwargs["additional_env"] = dict(spec.env)
    if spec.respawn_max_retries >= 0:
        kwargs["respawn_max_retries"] = spec.respawn_max_retries
    return kwargs


def process_arguments(spec: ProcessSpec) -> dict[str, Any]:
    """Keyword arguments of ``launch.actions.ExecuteProcess`` for one command entry."""
    cmd = list(spec.command)
    if cmd[0] in ("python", "python3"):
        cmd[0] = sys.executable  # as the pure-pip launcher does ("python" is often absent on Ubuntu)
    kwargs: dict[str, Any] = {
        "cmd": cmd,
        "name": spec.name,
        "respawn": spec.respawn,
        "respawn_delay": spec.respawn_delay,
        "output": "screen",
    }
    if spec.cwd is not None:
        kwargs["cwd"] = str(spec.cwd)
    if spec.env:
        kwargs["additional_env"] = dict(spec.env)
    if spec.respawn_max_retries >= 0:
        kwargs["respawn_max_retries"] = spec.respawn_max_retries
    return kwargs


def launch_entries(graph: Graph) -> list[tuple[str, dict[str, Any], bool]]:
    """``(kind, kwargs, required)`` per entry, kind ``"node"`` or ``"process"``, in file order.

    ``required`` entries get ``on_exit=Shutdown()`` in the launch file, which is what the pure-pip
    launcher does when a required process ends.
    """
    out: list[tuple[str, dict[str, Any], bool]] = []
    for entry in graph.entries:
        if isinstance(entry, NodeSpec):
            out.append(("node", node_arguments(entry), entry.required))
        else:
            out.append(("process", process_arguments(entry), entry.required))
    return out


def string_parameters_yaml_would_change(parameters: dict[str, Any]) -> list[str]:
    """Names of string values that launch_ros would re-read as YAML (``"true"`` -> bool).

    The pure-pip launcher keeps them strings; the launch file wraps these in
    ``ParameterValue(value, value_type=str)`` so both launchers give the node the same type.
    """
    names = []
    for name, value in parameters.items():
        if isinstance(value, str):
            try:
                parsed = yaml.safe_load(value)
            except yaml.YAMLError:
                continue
            if not isinstance(parsed, str):
                names.append(name)
    return names


def declared_arguments(graph_file: str | Path) -> list[dict[str, Any]]:
    """Keyword arguments of ``DeclareLaunchArgument`` for each argument of a graph file.

    With them ``ros2 launch ... --show-args`` lists the graph's own arguments.
    """
    out = []
    for spec in read_graph(graph_file).arguments.values():
        kwargs: dict[str, Any] = {"name": spec.name, "description": spec.description or spec.name}
        if spec.default is not None:
            kwargs["default_value"] = spec.default
        if spec.choices:
            kwargs["choices"] = list(spec.choices)
        out.append(kwargs)
    return out


def share_directory() -> Path | None:
    """The installed share directory of playmates_ros, where ament is present."""
    try:
        from ament_index_python.packages import (
            PackageNotFoundError,
            get_package_share_directory,
        )
    except ImportError:
        return None
    try:
        return Path(get_package_share_directory(PACKAGE))
    except PackageNotFoundError:
        return None


def load_for_launch(graph_name: str, configurations: dict[str, str], share: Path | None) -> Graph:
    """Find and load a graph with the launch configurations that are its declared arguments."""
    # Named graphs are looked up under the share (installed) or the repository (source tree).
    path = find_graph(graph_name, default_roots(Path.cwd() / "graph.yaml", share))
    declared = read_graph(path).arguments
    given = {k: v for k, v in configurations.items() if k in declared}
    return load_graph(path, given, share=share)


def generate_graph_launch_description(default_graph: str | None = None):  # pragma: no cover - needs ROS 2
    """A LaunchDescription that starts the graph named by the ``graph`` launch argument."""
    from launch.actions import DeclareLaunchArgument, OpaqueFunction

    from launch import LaunchDescription

    actions = [
        DeclareLaunchArgument(
            "graph",
            **({"default_value": default_graph} if default_graph else {}),
            description="graph file, or the name of one in share/playmates_ros/graphs/",
        )
    ]
    if default_graph:
        share = share_directory()
        path = find_graph(default_graph, default_roots(Path.cwd() / "graph.yaml", share))
        actions += [DeclareLaunchArgument(**kwargs) for kwargs in declared_arguments(path)]
    return LaunchDescription([*actions, OpaqueFunction(function=_launch_setup)])


def _launch_setup(context, *args, **kwargs):  # pragma: no cover - needs ROS 2
    from launch.actions import ExecuteProcess, Shutdown
    from launch_ros.actions import Node
    from launch_ros.parameter_descriptions import ParameterValue

    configurations = dict(context.launch_configurations)
    graph = load_for_launch(configurations.pop("graph"), configurations, share_directory())
    actions = []
    for kind, node_kwargs, required in launch_entries(graph):
        if required:
            node_kwargs["on_exit"] = Shutdown(reason=f"required {kind} {node_kwargs['name']} exited")
        if kind == "process":
            actions.append(ExecuteProcess(**node_kwargs))
            continue
        for params in node_kwargs["parameters"]:
            if isinstance(params, dict):
                for name in string_parameters_yaml_would_change(params):
                    params[name] = ParameterValue(params[name], value_type=str)
        actions.append(Node(**node_kwargs))
    return actions
