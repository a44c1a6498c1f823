"""ROS 2 command-line conventions (rcl's ``--ros-args``), parsed without rcl.

Supported: ``-p/--param [node:]name:=value`` (value typed by YAML, as rcl does),
``--params-file FILE`` (ROS 2 parameter YAML), ``-r/--remap [node:]from:=to`` incl.
``__ns``/``__node``/``__name``, ``--log-level [name:=]LEVEL``, ``-e/--enclave``, and rcl's
logging switches (accepted, no effect here). Anything else inside ``--ros-args`` is an error that
names the argument, like rcl's UnknownROSArgsError.
"""

from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from playmates.runtime.errors import DdsRuntimeError

_IGNORED_FLAGS = {
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
}
_LEVELS = {"debug": 10, "info": 20, "warn": 30, "warning": 30, "error": 40, "fatal": 50, "unset": 0}


class ArgumentError(DdsRuntimeError):
    """A ROS command-line argument that cannot be parsed."""


@dataclass
class Remap:
    node: str | None
    source: str
    target: str


@dataclass
class ParamRule:
    """Parameters for nodes whose fully qualified name matches ``pattern`` (fnmatch-like)."""

    pattern: str
    values: dict[str, Any]
    origin: str


@dataclass
class RosArguments:
    """Everything found in the ``--ros-args`` sections of one argument list."""

    remaps: list[Remap] = field(default_factory=list)
    params: list[ParamRule] = field(default_factory=list)
    log_levels: dict[str, int] = field(default_factory=dict)
    default_log_level: int | None = None
    enclave: str | None = None
    unparsed: list[str] = field(default_factory=list)

    def node_name(self, node: str) -> str | None:
        return self._special("__node", node) or self._special("__name", node)

    def namespace(self, node: str) -> str | None:
        return self._special("__ns", node)

    def _special(self, key: str, node: str) -> str | None:
        found = None
        for r in self.remaps:
            if r.source == key and (r.node is None or r.node == node):
                found = r.target
        return found

    def parameters_for(self, fq_node: str, node: str) -> dict[str, Any]:
        """Overrides for one node: later arguments win; within one params file, the node's own
        section wins over wildcard sections wherever they appear in the file."""
        out: dict[str, Any] = {}
        groups: list[list[ParamRule]] = []
        for rule in self.params:
            if groups and groups[-1][0].origin == rule.origin and rule.origin != "command line":
                groups[-1].append(rule)
            else:
                groups.append([rule])
        for group in groups:
            for rule in sorted(group, key=lambda r: "*" not in r.pattern):
                if _node_matches(rule.pattern, fq_node, node):
                    out.update(rule.values)
        return out


def _node_matches(pattern: str, fq_node: str, node: str) -> bool:
    if pattern == "":
        return True
    if not pattern.startswith("/"):
        pattern = "/" + pattern
    # rcl wildcards: '*' one token, '**' any number of tokens.
    regex = "^" + re.escape(pattern).replace(r"/\*\*", "(/[^/]+)*").replace(r"\*\*", ".*").replace(r"\*", "[^/]*") + "$"
    return re.match(regex, fq_node) is not None or fnmatch.fnmatchcase(fq_node, pattern)


def split_ros_args(args: list[str] | None) -> tuple[list[str], list[str]]:
    """(ROS arguments, the rest) of an argv-like list; ``--`` ends a ``--ros-args`` section."""
    ros: list[str] = []
    rest: list[str] = []
    inside = False
    for arg in args or []:
        if arg == "--ros-args":
            inside = True
            continue
        if inside and arg == "--":
            inside = False
            continue
        (ros if inside else rest).append(arg)
    return ros, rest


def remove_ros_args(args: list[str] | None = None) -> list[str]:
    """rclpy.utilities.remove_ros_args."""
    import sys

    return split_ros_args(sys.argv if args is None else args)[1]


def parse_value(text: str, what: str) -> Any:
    """A ``-p`` value, typed like rcl does it (YAML scalars and flat lists)."""
    try:
        value = yaml.safe_load(text) if text != "" else ""
    except yaml.YAMLError as exc:
        raise ArgumentError(f"cannot parse value {text!r} of {what}: {exc}; quote strings that look like YAML") from None
    if value is None:
        raise ArgumentError(f"{what} has no value ({text!r}); write -p name:=value")
    if isinstance(value, dict):
        raise ArgumentError(f"{what}: {text!r} is a mapping; a parameter value is a scalar or a list")
    return value


def flatten(prefix: str, values: dict[str, Any], origin: str) -> dict[str, Any]:
    """Nested YAML mappings -> dotted parameter names."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            out.update(flatten(name, value, origin))
        elif value is None:
            raise ArgumentError(f"parameter '{name}' in {origin} has no value; give one or remove the key")
        else:
            out[name] = value
    return out


def load_params_file(path: str | Path) -> list[ParamRule]:
    """A ROS 2 parameter file: ``node:``/``/ns/node:``/``/**:`` -> ``ros__parameters:`` -> values."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ArgumentError(f"cannot read parameter file {path}: {exc.strerror}; check the --params-file path") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ArgumentError(f"parameter file {path} is not valid YAML: {exc}") from None
    if doc is None:
        return []
    if not isinstance(doc, dict):
        raise ArgumentError(f"parameter file {path} must map node names to 'ros__parameters:' (see ROS 2 docs)")
    rules: list[ParamRule] = []

    def walk(prefix: str, node: dict[str, Any]) -> None:
        for key, value in node.items():
            key = str(key)
            if key == "ros__parameters":
                if not isinstance(value, dict):
                    raise ArgumentError(f"{path}: 'ros__parameters' under '{prefix or '/'}' must be a mapping")
                rules.append(ParamRule(prefix or "/**", flatten("", value, str(path)), str(path)))
            elif isinstance(value, dict):
                walk(f"{prefix}/{key.lstrip('/')}" if prefix else ("/" + key.lstrip("/")), value)
            else:
                raise ArgumentError(
                    f"{path}: '{key}' under '{prefix or '/'}' is not a node; parameters go under "
                    "'<node>: ros__parameters:'"
                )

    walk("", doc)
    if not rules:
        raise ArgumentError(f"parameter file {path} has no 'ros__parameters' section")
    return rules


def _split_rule(text: str, flag: str) -> tuple[str | None, str, str]:
    if ":=" not in text:
        raise ArgumentError(f"'{flag} {text}' is missing ':='; write {flag} name:=value")
    left, right = text.split(":=", 1)
    node = None
    if ":" in left:
        node, left = left.split(":", 1)
    if not left:
        raise ArgumentError(f"'{flag} {text}' has an empty name")
    return node, left, right


def parse_ros_args(ros: list[str]) -> RosArguments:
    """Parse the contents of ``--ros-args`` sections (see module doc)."""
    out = RosArguments()
    i = 0
    unknown: list[str] = []

    def value_of(flag: str) -> str:
        nonlocal i
        if i + 1 >= len(ros):
            raise ArgumentError(f"'{flag}' needs a value after it")
        i += 1
        return ros[i]

    while i < len(ros):
        arg = ros[i]
        if arg in ("-p", "--param"):
            node, name, raw = _split_rule(value_of(arg), arg)
            value = parse_value(raw, f"parameter '{name}'")
            out.params.append(ParamRule(node or "/**", {name: value}, "command line"))
        elif arg == "--params-file":
            out.params.extend(load_params_file(value_of(arg)))
        elif arg in ("-r", "--remap"):
            node, source, target = _split_rule(value_of(arg), arg)
            if source in ("__ns",) and not target.startswith("/"):
                target = "/" + target
            out.remaps.append(Remap(node, source, target))
        elif arg == "--log-level":
            text = value_of(arg)
            if ":=" in text:
                name, level = text.split(":=", 1)
                out.log_levels[name] = _level(level)
            else:
                out.default_log_level = _level(text)
        elif arg in ("-e", "--enclave"):
            out.enclave = value_of(arg)
        elif arg == "--log-file-name" or arg == "--log-config-file":
            value_of(arg)
        elif arg in _IGNORED_FLAGS:
            pass
        else:
            unknown.append(arg)
        i += 1
    if unknown:
        raise ArgumentError(
            f"unknown ROS arguments {unknown}; inside --ros-args use -p name:=value, --params-file FILE, "
            "-r from:=to, --log-level LEVEL (end the section with --)"
        )
    return out


def _level(text: str) -> int:
    level = _LEVELS.get(text.strip().lower())
    if level is None:
        raise ArgumentError(f"unknown log level {text!r}; use one of debug, info, warn, error, fatal")
    return level


def parse(args: list[str] | None) -> RosArguments:
    ros, rest = split_ros_args(args)
    parsed = parse_ros_args(ros)
    parsed.unparsed = rest
    return parsed
