"""Every parameter a shipped graph, launch file or params file sets is one its node declares.

rclpy ignores an override of an undeclared parameter without a word, so a misspelt or stale
name in a graph does nothing (the example params file set four that blob_detector does not
have). The names a node declares come from its source where they are all literal
(``declare_parameter("name", ...)``), and from the running node (``playmates param list``)
where they are computed (blob_detector's template fields, sound_detector's settings).
"""

from __future__ import annotations

import ast
from pathlib import Path

import yaml

from playmates.launch.graph import NodeSpec, load_graph
from support.processes import start_node, start_playmates

ROOT = Path(__file__).resolve().parents[2]
NODES = ROOT / "ros_ws" / "src" / "playmates_ros" / "playmates_ros"
SHIPPED = sorted([*(ROOT / "ros_ws" / "src" / "playmates_ros" / "graphs").glob("*.yaml"),
                  *(ROOT / "ros_ws" / "src" / "playmates_ros" / "launch" / n for n in ("sim.launch.yaml", "robot.launch.yaml")),
                  *(p for p in (ROOT / "src" / "playmates" / "launch" / "examples").glob("*.yaml")
                    if not p.name.endswith(".params.yaml"))])
#: Every params file shipped, each of which some shipped graph must use (so it is checked below).
PARAMS_FILES = sorted(p for p in ROOT.glob("**/*.params.yaml") if ".venv" not in p.parts)
#: rclpy declares these on every node.
ALWAYS = {"use_sim_time", "start_type_description_service"}


def literal_declarations(module: Path) -> set[str] | None:
    """The names a node module declares, or None when one of them is computed."""
    tree = ast.parse(module.read_text())
    aliases = {t.id for node in ast.walk(tree) if isinstance(node, ast.Assign)
               and isinstance(node.value, ast.Attribute) and node.value.attr == "declare_parameter"
               for t in node.targets if isinstance(t, ast.Name)}
    names: set[str] = set()
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        if (isinstance(func, ast.Attribute) and func.attr == "declare_parameter") or (
                isinstance(func, ast.Name) and func.id in aliases):
            first = node.args[0] if node.args else None
            if not (isinstance(first, ast.Constant) and isinstance(first.value, str)):
                return None
            names.add(first.value)
    return names


def flat(mapping: dict, prefix: str = "") -> set[str]:
    out = set()
    for key, value in mapping.items():
        out |= flat(value, f"{prefix}{key}.") if isinstance(value, dict) else {f"{prefix}{key}"}
    return out


def what_graphs_set() -> dict[str, dict[str, set[str]]]:
    """executable -> {where: parameter names} over every shipped file, with default arguments."""
    out: dict[str, dict[str, set[str]]] = {}
    for path in SHIPPED:
        graph = load_graph(path, {"robots": "jimmy"} if path.name == "two_robots.yaml" else {})
        for entry in graph.entries:
            if not isinstance(entry, NodeSpec):
                continue
            for item in entry.parameters:
                if isinstance(item, Path):
                    data = yaml.safe_load(item.read_text())
                    names = set().union(*(flat(section.get("ros__parameters", {}))
                                          for section in data.values() if isinstance(section, dict)))
                    where = str(item.relative_to(ROOT))
                else:
                    names, where = set(item), f"{path.relative_to(ROOT)} ({entry.label})"
                out.setdefault(entry.executable, {}).setdefault(where, set()).update(names)
    return out


def running_declarations(executable: str) -> set[str]:
    with start_node(executable, "-r", f"__node:=probe_{executable}") as node:
        node.wait_for_line(r"detecting|listening|sound|started", timeout=60)
        with start_playmates("param", "list", f"/probe_{executable}") as listing:
            assert listing.wait_exit(60) == 0, listing.output
    return {line.strip() for line in listing.stdout_lines if line.startswith("  ")}


def test_every_shipped_parameter_is_declared_by_its_node():
    sets = what_graphs_set()
    assert {"blob_detector", "dynamixel", "behaviour", "learner"} <= set(sets)
    used = {where for by_file in sets.values() for where in by_file}
    assert PARAMS_FILES and {str(p.relative_to(ROOT)) for p in PARAMS_FILES} <= used, "a params file no graph uses"
    undeclared = []
    for executable, by_file in sorted(sets.items()):
        declared = literal_declarations(NODES / f"{executable}.py")
        if declared is None:
            declared = running_declarations(executable)
        for where, names in sorted(by_file.items()):
            for name in sorted(names - declared - ALWAYS):
                undeclared.append(f"{where}: {executable} does not declare {name!r}")
    assert undeclared == [], "\n".join(undeclared)


def test_the_source_reading_sees_a_node_declaration():
    """The AST reading is not vacuous: it finds the dynamixel node's own names and the computed ones."""
    assert {"robot", "port", "latency_ms", "frame_prefix", "camera_file"} <= literal_declarations(NODES / "dynamixel.py")
    assert {"robot", "role", "strategy", "state_file"} <= literal_declarations(NODES / "behaviour.py")
    assert literal_declarations(NODES / "blob_detector.py") is None
