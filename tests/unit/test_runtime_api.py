"""Every rclpy name the runtime offers has rclpy Jazzy's parameter names, in the same order.

The reference is tests/data/rclpy-jazzy-api.json, a copy of the project's
shared/reference/rclpy-jazzy-api.json (rclpy Jazzy's names, read from its sources with ast).
"""

from __future__ import annotations

import importlib
import inspect
import json
import re
from pathlib import Path

import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "rclpy-jazzy-api.json"
MODULES = {
    "rclpy": "playmates.runtime",
    "rclpy.node": "playmates.runtime.node",
    "rclpy.publisher": "playmates.runtime.publisher",
    "rclpy.subscription": "playmates.runtime.subscription",
    "rclpy.timer": "playmates.runtime.timer",
    "rclpy.qos": "playmates.runtime.qos",
    "rclpy.parameter": "playmates.runtime.parameter",
    "rclpy.executors": "playmates.runtime.executors",
    "rclpy.time": "playmates.runtime.time",
    "rclpy.duration": "playmates.runtime.duration",
    "rclpy.clock": "playmates.runtime.clock",
    "rclpy.impl.rcutils_logger": "playmates.runtime.rcutils_logger",
}
#: What node code and the lead's playmates_ros.ros rely on: these must exist.
REQUIRED = {
    "rclpy": ["init", "shutdown", "spin", "spin_once", "spin_until_future_complete", "create_node", "get_global_executor"],
    "rclpy.node": ["Node"],
    "rclpy.executors": ["SingleThreadedExecutor", "MultiThreadedExecutor", "Executor"],
    "rclpy.time": ["Time"],
    "rclpy.duration": ["Duration"],
    "rclpy.parameter": ["Parameter"],
    "rclpy.qos": ["QoSProfile", "HistoryPolicy", "ReliabilityPolicy", "DurabilityPolicy", "QoSPresetProfiles"],
    "rclpy.clock": ["Clock", "ROSClock"],
    "rclpy.impl.rcutils_logger": ["RcutilsLogger"],
}


def _reference() -> dict:
    return json.loads(REFERENCE.read_text())["api"]


def _params(signature: str) -> list[str]:
    """'f(self, a, *, b=None, **kw)' -> ['self', 'a', '*', 'b', '**kw']."""
    inner = signature[signature.index("(") + 1 : signature.rindex(")")]
    out = []
    depth = 0
    token = ""
    for ch in inner + ",":
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            name = token.strip().split("=")[0].strip()
            if name:
                out.append(name)
            token = ""
        else:
            token += ch
    return out


def _ours(obj) -> list[str]:
    sig = inspect.signature(obj)
    out = []
    star_done = False
    for p in sig.parameters.values():
        if p.kind is p.KEYWORD_ONLY and not star_done:
            out.append("*")
            star_done = True
        if p.kind is p.VAR_POSITIONAL:
            out.append("*" + p.name)
            star_done = True
        elif p.kind is p.VAR_KEYWORD:
            out.append("**" + p.name)
        else:
            out.append(p.name)
    return out


def _cases():
    ref = _reference()
    for module, entries in ref.items():
        ours = importlib.import_module(MODULES[module])
        for name, value in entries.items():
            if name == "module_level_profiles":
                continue
            if isinstance(value, dict):
                cls = getattr(ours, name, None)
                if cls is None:
                    continue
                for member, sig in value.items():
                    yield pytest.param(module, name, member, sig, id=f"{module}.{name}.{member}")
            else:
                yield pytest.param(module, None, name, value, id=f"{module}.{name}")


@pytest.mark.parametrize(("module", "cls_name", "member", "reference"), list(_cases()))
def test_offered_names_match_rclpy(module, cls_name, member, reference):
    ours = importlib.import_module(MODULES[module])
    owner = getattr(ours, cls_name) if cls_name else ours
    raw = inspect.getattr_static(owner, member, None)
    if raw is None:
        if cls_name is None:
            pytest.fail(f"{module}.{member} is not offered")
        return  # a method we do not offer: nothing to compare
    if re.fullmatch(r"-?\d+", reference):
        # enum member: same value
        assert int(getattr(owner, member)) == int(reference)
        return
    if isinstance(raw, property):
        # rclpy lists properties by their setter's signature; the name is what must match.
        return
    func = raw.__func__ if isinstance(raw, (classmethod, staticmethod)) else raw
    expected = _params(reference)
    got = _ours(func)
    if isinstance(raw, classmethod) and got and got[0] != "cls":
        got = ["cls", *got]
    assert got == expected, f"{module}.{cls_name or ''}.{member}: ours {got}, rclpy {expected}"


def test_required_names_exist():
    for module, names in REQUIRED.items():
        ours = importlib.import_module(MODULES[module])
        missing = [n for n in names if not hasattr(ours, n)]
        assert not missing, f"{MODULES[module]} lacks {missing}"


def test_every_qos_preset_of_rclpy_exists_with_rmw_values():
    from playmates.runtime import qos

    for name in _reference()["rclpy.qos"]["module_level_profiles"]:
        assert isinstance(getattr(qos, name), qos.QoSProfile), name
    assert (qos.qos_profile_sensor_data.depth, qos.qos_profile_sensor_data.reliability) == (5, qos.ReliabilityPolicy.BEST_EFFORT)
    assert (qos.qos_profile_default.depth, qos.qos_profile_default.reliability) == (10, qos.ReliabilityPolicy.RELIABLE)
    assert qos.qos_profile_parameters.depth == 1000
    assert qos.qos_profile_system_default.history == qos.HistoryPolicy.SYSTEM_DEFAULT


def test_node_offers_every_method_the_nodes_use():
    from playmates.runtime.node import Node

    used = [
        "create_publisher", "create_subscription", "create_timer", "declare_parameter", "declare_parameters",
        "get_parameter", "get_parameters", "has_parameter", "set_parameters", "add_on_set_parameters_callback",
        "get_logger", "get_clock", "get_name", "get_namespace", "get_fully_qualified_name", "destroy_node",
        "count_publishers", "count_subscribers", "get_topic_names_and_types", "get_node_names",
        "get_node_names_and_namespaces", "resolve_topic_name",
    ]
    assert [m for m in used if not callable(getattr(Node, m, None))] == []
