"""The graph description: one YAML file per graph, read by both launchers.

A ROS 2 launch YAML file (``launch:``, read by playmates.launch.ros2_yaml) gives the same Graph,
so one file runs under ``ros2 launch`` and ``playmates launch``. A graph file declares arguments
and a list of entries; each entry is a ROS node (``executable:``),
a plain process (``command:``, e.g. the simulated hardware) or a group (``nodes:``, optionally
repeated ``for_each`` value of a variable, e.g. once per robot). :func:`read_graph` checks the
structure (unknown keys, wrong types) without evaluating anything; :func:`load_graph` applies
argument values and substitutions and returns plain, fully resolved specs. The format is in
docs/launch.md.
"""

from __future__ import annotations

import difflib
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from playmates.launch.errors import LaunchError
from playmates.launch.substitution import Substituter

#: The ament package the nodes live in, unless an entry says otherwise.
DEFAULT_PACKAGE = "playmates_ros"
#: Where named graphs live, relative to a search root (the repository or the package share).
GRAPH_DIRS = ("ros_ws/src/playmates_ros/graphs", "graphs")
#: Where named ROS 2 launch YAML files live (``NAME.launch.yaml``); a graph of the same name wins.
LAUNCH_DIRS = ("ros_ws/src/playmates_ros/launch", "launch")

TOP_KEYS = {
    "name": "a short name for the graph",
    "description": "what the graph runs",
    "arguments": "name: default, or name: {default, description, choices}",
    "nodes": "the list of entries",
}
COMMON_KEYS = {"name", "env", "required", "respawn", "respawn_delay", "respawn_max_retries", "if", "unless"}
NODE_KEYS = COMMON_KEYS | {"executable", "package", "module", "namespace", "parameters", "remappings", "arguments",
                           "container"}
PROCESS_KEYS = COMMON_KEYS | {"command", "cwd"}
GROUP_KEYS = {"nodes", "for_each", "namespace", "if", "unless"}
ARGUMENT_KEYS = {"default", "description", "choices"}

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_PROCESS_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-/]*\Z")
_TRUE = {"true", "1"}
_FALSE = {"false", "0"}


# --------------------------------------------------------------------------- model


@dataclass(frozen=True)
class ArgumentSpec:
    """One declared graph argument (``name:=value`` on the command line)."""

    name: str
    default: str | None
    description: str = ""
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class GraphDescription:
    """A graph file as read and checked, before any argument is applied."""

    path: Path
    name: str
    description: str
    arguments: dict[str, ArgumentSpec]
    entries: list[dict[str, Any]]


@dataclass(frozen=True)
class NodeSpec:
    """One ROS node, fully resolved: what both launchers start."""

    name: str
    namespace: str
    executable: str
    package: str = DEFAULT_PACKAGE
    module: str = ""
    #: Parameter files (absolute paths) and inline parameters (flat ``dotted.name: value``), in order.
    parameters: tuple[Path | dict[str, Any], ...] = ()
    remappings: tuple[tuple[str, str], ...] = ()
    arguments: tuple[str, ...] = ()
    env: dict[str, str] = field(default_factory=dict)
    required: bool = True
    respawn: bool = False
    respawn_delay: float = 1.0
    respawn_max_retries: int = -1
    where: str = ""
    #: The container process this node runs in with others (playmates.launch.containers), or "".
    container: str = ""

    @property
    def full_name(self) -> str:
        """The node's fully qualified name, e.g. ``/jimmy/blob_detector``."""
        return self.namespace.rstrip("/") + "/" + self.name

    @property
    def label(self) -> str:
        """The output prefix, e.g. ``jimmy/blob_detector``."""
        return self.full_name.lstrip("/")

    def ros_args(self) -> list[str]:
        """The ROS 2 command-line arguments that give the node its name, parameters and remaps."""
        args = ["--ros-args", "-r", f"__node:={self.name}", "-r", f"__ns:={self.namespace}"]
        for item in self.parameters:
            if isinstance(item, Path):
                args += ["--params-file", str(item)]
            else:
                for key, value in item.items():
                    args += ["-p", f"{key}:={format_parameter_value(value)}"]
        for source, target in self.remappings:
            args += ["-r", f"{source}:={target}"]
        return args

    def command(self, python: str) -> list[str]:
        """The pure-pip command line: ``python -m <package>.<executable> [args] --ros-args ...``."""
        return [python, "-m", self.module or f"{self.package}.{self.executable}", *self.arguments, *self.ros_args()]


@dataclass(frozen=True)
class ProcessSpec:
    """A plain process (``command:`` entry), e.g. ``playmates sim``."""

    name: str
    command: tuple[str, ...]
    cwd: Path | None = None
    env: dict[str, str] = field(default_factory=dict)
    required: bool = True
    respawn: bool = False
    respawn_delay: float = 1.0
    respawn_max_retries: int = -1
    where: str = ""

    @property
    def label(self) -> str:
        """The output prefix: the entry's name."""
        return self.name


Entry = NodeSpec | ProcessSpec


@dataclass(frozen=True)
class Graph:
    """A graph with its arguments applied: the entries to start, in file order."""

    path: Path
    name: str
    description: str
    arguments: dict[str, str]
    entries: tuple[Entry, ...]
    roots: tuple[Path, ...]

    @property
    def nodes(self) -> tuple[NodeSpec, ...]:
        """Only the ROS node entries."""
        return tuple(e for e in self.entries if isinstance(e, NodeSpec))


# --------------------------------------------------------------------------- reading


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate mapping keys (PyYAML keeps the last one silently)."""


def _construct_unique_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: set[Any] = set()
    for key_node, _value in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            mark = key_node.start_mark
            raise LaunchError(
                f"{mark.name} line {mark.line + 1}, column {mark.column + 1}: duplicate key {key!r}; "
                "each key may appear once in a mapping"
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping)


def _load_yaml(path: Path, what: str) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise LaunchError(f"{what} {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise LaunchError(f"{what} {path} cannot be read: {exc}") from None
    try:
        loader = _UniqueKeyLoader(text)
        loader.name = str(path)
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        raise LaunchError(f"{what} {path} is not valid YAML: {exc}") from None


def _unknown_keys(keys: Iterable[str] | Mapping[str, Any], allowed: Iterable[str], where: str, kind: str) -> None:
    allowed = sorted(allowed)
    for key in keys:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            if isinstance(keys, Mapping) and keys[key] is None and " " in str(key):
                hint += "; a comma inside a {flow: mapping} value splits it, so quote that value"
            article = "an" if kind[0] in "aeiou" else "a"
            raise LaunchError(f"{where}: unknown key {key!r} in {article} {kind}{hint}; allowed: {', '.join(allowed)}")


def _scalar_text(value: Any) -> str:
    """An argument value as launch would see it: YAML true -> 'true', 3 -> '3'."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _is_scalar(value: Any) -> bool:
    return isinstance(value, (str, int, float, bool))


def read_graph(path: str | os.PathLike[str]) -> GraphDescription:
    """Read and check a graph file's structure; raise LaunchError naming the first problem.

    For a ROS 2 launch YAML file only the arguments are read (its actions are evaluated by
    :func:`load_graph`, as launch evaluates them).
    """
    path = Path(path)
    from playmates.launch.ros2_yaml import is_launch_file, launch_arguments

    if is_launch_file(path):
        name = path.name.removesuffix(".yaml").removesuffix(".yml").removesuffix(".launch")
        return GraphDescription(path, name, "", launch_arguments(path), [])
    data = _load_yaml(path, "graph file")
    if not isinstance(data, dict):
        raise LaunchError(f"{path}: a graph file is a mapping with 'arguments:' and 'nodes:', not {type(data).__name__}")
    _unknown_keys(data, TOP_KEYS, str(path), "graph")
    if "nodes" not in data:
        raise LaunchError(f"{path}: no 'nodes:' list; a graph needs at least one entry")
    arguments = _read_arguments(data.get("arguments") or {}, f"{path}: arguments")
    entries = data["nodes"]
    if not isinstance(entries, list) or not entries:
        raise LaunchError(f"{path}: 'nodes:' must be a non-empty list of entries")
    _check_entries(entries, f"{path}: nodes")
    name = data.get("name", path.stem)
    return GraphDescription(path, str(name), str(data.get("description", "")), arguments, entries)


def _read_arguments(raw: Any, where: str) -> dict[str, ArgumentSpec]:
    if not isinstance(raw, dict):
        raise LaunchError(f"{where}: must be a mapping name -> default (or -> {{default, description, choices}})")
    specs: dict[str, ArgumentSpec] = {}
    for name, value in raw.items():
        if not isinstance(name, str) or not _IDENT.match(name):
            raise LaunchError(f"{where}: argument name {name!r} must be an identifier (letters, digits, _)")
        here = f"{where}.{name}"
        if isinstance(value, dict):
            _unknown_keys(value, ARGUMENT_KEYS, here, "argument")
            default = value.get("default")
            choices = value.get("choices") or []
            if not isinstance(choices, list) or not all(_is_scalar(c) for c in choices):
                raise LaunchError(f"{here}: 'choices' must be a list of values")
            if default is not None and not _is_scalar(default):
                raise LaunchError(f"{here}: 'default' must be a single value (a string, number or bool)")
            specs[name] = ArgumentSpec(
                name,
                None if default is None else _scalar_text(default),
                str(value.get("description", "")),
                tuple(_scalar_text(c) for c in choices),
            )
        elif value is None or _is_scalar(value):
            specs[name] = ArgumentSpec(name, None if value is None else _scalar_text(value))
        else:
            raise LaunchError(f"{here}: must be a default value or a mapping {{default, description, choices}}")
    return specs


def _entry_where(where: str, i: int, entry: dict[str, Any]) -> str:
    label = entry.get("name") or entry.get("executable")
    return f"{where}[{i}]" + (f" ({label})" if isinstance(label, str) else "")


def _check_entries(entries: list[Any], where: str) -> None:
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict):
            raise LaunchError(f"{where}[{i}]: an entry is a mapping (with executable:, command: or nodes:), not {entry!r}")
        here = _entry_where(where, i, entry)
        kinds = [k for k in ("executable", "command", "nodes") if k in entry]
        if len(kinds) != 1:
            raise LaunchError(
                f"{here}: an entry needs exactly one of 'executable:' (a ROS node), 'command:' (a process) "
                f"or 'nodes:' (a group); it has {', '.join(kinds) or 'none'}"
            )
        kind = kinds[0]
        if kind == "executable":
            _unknown_keys(entry, NODE_KEYS, here, "node entry")
            _check_node(entry, here)
        elif kind == "command":
            _unknown_keys(entry, PROCESS_KEYS, here, "command entry")
            if "name" not in entry:
                raise LaunchError(f"{here}: a command entry needs a 'name:' (it prefixes the process's output)")
            command = entry["command"]
            if not (isinstance(command, str) and command.strip()) and not (
                isinstance(command, list) and command and all(_is_scalar(c) for c in command)
            ):
                raise LaunchError(f"{here}: 'command:' must be a non-empty list of words (or one string)")
        else:
            _unknown_keys(entry, GROUP_KEYS, here, "group")
            if not isinstance(entry["nodes"], list) or not entry["nodes"]:
                raise LaunchError(f"{here}: a group's 'nodes:' must be a non-empty list of entries")
            for_each = entry.get("for_each")
            if for_each is not None:
                if not isinstance(for_each, dict) or len(for_each) != 1:
                    raise LaunchError(f"{here}: 'for_each:' is one variable and its values, e.g. {{robot: [jimmy, jenny]}}")
                ((var, values),) = for_each.items()
                if not isinstance(var, str) or not _IDENT.match(var):
                    raise LaunchError(f"{here}: for_each variable {var!r} must be an identifier")
                if not isinstance(values, (str, list)) or (isinstance(values, list) and not all(_is_scalar(v) for v in values)):
                    raise LaunchError(f"{here}: for_each values must be a list, or a string like '${{robots}}'")
            _check_entries(entry["nodes"], f"{here}.nodes")
        for key in ("env",):
            if key in entry and (
                not isinstance(entry[key], dict) or not all(_is_scalar(v) for v in entry[key].values())
            ):
                raise LaunchError(f"{here}: '{key}:' must be a mapping NAME: value")


def _check_node(entry: dict[str, Any], here: str) -> None:
    for key in ("executable", "package", "module", "name", "namespace"):
        if key in entry and not isinstance(entry[key], str):
            raise LaunchError(f"{here}: '{key}:' must be a string, not {entry[key]!r}")
    params = entry.get("parameters", [])
    if not isinstance(params, list) or not all(isinstance(p, (str, dict)) for p in params):
        raise LaunchError(f"{here}: 'parameters:' must be a list of parameter files (strings) and mappings")
    remaps = entry.get("remappings", {})
    if not isinstance(remaps, (dict, list)):
        raise LaunchError(f"{here}: 'remappings:' must be a mapping from: to, or a list of 'from:=to'")
    args = entry.get("arguments", [])
    if not isinstance(args, list) or not all(_is_scalar(a) for a in args):
        raise LaunchError(f"{here}: 'arguments:' must be a list of words")


# --------------------------------------------------------------------------- resolving


def parse_assignments(items: Sequence[str]) -> dict[str, str]:
    """``["robot:=jimmy", ...]`` -> ``{"robot": "jimmy"}``; raise LaunchError on a malformed item."""
    values: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not _IDENT.match(name):
            raise LaunchError(f"argument {item!r} is not NAME:=VALUE (e.g. robot:=jimmy)")
        values[name] = value
    return values


def find_repo(start: Path) -> Path | None:
    """The repository root above ``start`` (the directory with pyproject.toml and ros_ws/)."""
    for folder in (start, *start.parents):
        if (folder / "pyproject.toml").is_file() and (folder / "ros_ws").is_dir():
            return folder
    return None


def default_roots(graph_path: Path, share: Path | None = None) -> tuple[Path, ...]:
    """Where relative paths are looked up: $PLAYMATES_ROOT, the repo, the package share, the graph's folder."""
    roots: list[Path] = []
    if os.environ.get("PLAYMATES_ROOT"):
        roots.append(Path(os.environ["PLAYMATES_ROOT"]))
    repo = find_repo(graph_path.resolve().parent) or find_repo(Path(__file__).resolve().parent)
    if repo is not None:
        roots.append(repo)
    if share is not None:
        roots.append(share)
    elif repo is not None:
        roots.append(repo / "ros_ws" / "src" / "playmates_ros")
    roots.append(graph_path.resolve().parent)
    unique: list[Path] = []
    for root in roots:
        root = root.resolve()
        if root not in unique:
            unique.append(root)
    return tuple(unique)


def find_graph(name_or_path: str, roots: Sequence[Path] | None = None) -> Path:
    """A graph file given as a path, or by name (``robot`` -> .../graphs/robot.yaml)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    if roots is None:
        roots = default_roots(Path.cwd() / "graph.yaml")
    stem = path.name if path.suffix in (".yaml", ".yml") else f"{path.name}.yaml"
    candidates: list[Path] = []
    if len(path.parts) == 1:
        if path.name.endswith((".launch.yaml", ".launch.yml")):
            names = [(LAUNCH_DIRS, path.name)]
        else:
            names = [(GRAPH_DIRS, stem if path.suffix else f"{path.name}.yaml")]
        if not path.suffix:
            names.append((LAUNCH_DIRS, f"{path.name}.launch.yaml"))
        for folders, file in names:
            for root in roots:
                for folder in folders:
                    candidate = root / folder / file
                    candidates.append(candidate)
                    if candidate.is_file():
                        return candidate
    available = sorted({p.stem for c in candidates if c.parent.is_dir() for p in c.parent.glob("*.yaml")})
    raise LaunchError(
        f"graph {name_or_path!r} not found (no such file"
        + (f", nor {', '.join(str(c) for c in candidates[:3])}" if candidates else "")
        + ")"
        + (f"; named graphs: {', '.join(available)}" if available else "")
    )


class _Resolver:
    def __init__(self, desc: GraphDescription, roots: tuple[Path, ...], environ: Mapping[str, str] | None) -> None:
        self.desc = desc
        self.roots = roots
        self.environ = environ

    def resolve_path(self, relative: str, where: str) -> str:
        path = Path(os.path.expanduser(relative))
        if path.is_absolute():
            if not path.exists():
                raise LaunchError(f"{where}: {path} does not exist")
            return str(path)
        tried = [root / path for root in self.roots]
        for candidate in tried:
            if candidate.exists():
                return str(candidate)
        raise LaunchError(
            f"{where}: {relative!r} not found; looked in {', '.join(str(t) for t in tried)} "
            "(paths are relative to the repository or the package share; set PLAYMATES_ROOT to add a root)"
        )

    def arguments(self, given: Mapping[str, str], strict: bool) -> dict[str, str]:
        desc = self.desc
        if strict:
            for name in given:
                if name not in desc.arguments:
                    close = difflib.get_close_matches(name, list(desc.arguments), n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                    raise LaunchError(
                        f"{desc.path}: no argument {name!r}{hint}; it declares: "
                        f"{', '.join(desc.arguments) or 'none'}"
                    )
        values: dict[str, str] = {}
        for name, spec in desc.arguments.items():
            if name in given:
                value = given[name]
            elif spec.default is None:
                raise LaunchError(f"{desc.path}: argument {name!r} has no default; pass {name}:=VALUE")
            else:
                # Defaults may refer to earlier arguments (``hw: hw/${robot}.yaml``).
                value = Substituter(values, self.resolve_path, self.environ)(
                    spec.default, f"{desc.path}: arguments.{name}.default"
                )
            if spec.choices and value not in spec.choices:
                raise LaunchError(
                    f"{desc.path}: argument {name}:={value!r} is not one of {', '.join(spec.choices)}"
                )
            values[name] = value
        return values

    # -- entries

    def entries(self, raw: list[dict[str, Any]], sub: Substituter, where: str, group_ns: str) -> list[Entry]:
        out: list[Entry] = []
        for i, entry in enumerate(raw):
            here = _entry_where(where, i, entry)
            if not self._condition(entry, sub, here):
                continue
            if "nodes" in entry:
                out += self._group(entry, sub, here, group_ns)
            elif "command" in entry:
                out.append(self._process(entry, sub, here))
            else:
                out.append(self._node(entry, sub, here, group_ns))
        return out

    def _condition(self, entry: dict[str, Any], sub: Substituter, here: str) -> bool:
        ok = True
        if "if" in entry:
            ok = self._bool(entry["if"], sub, f"{here}.if")
        if ok and "unless" in entry:
            ok = not self._bool(entry["unless"], sub, f"{here}.unless")
        return ok

    def _group(self, entry: dict[str, Any], sub: Substituter, here: str, group_ns: str) -> list[Entry]:
        namespace = group_ns
        for_each = entry.get("for_each")
        if for_each is None:
            if "namespace" in entry:
                namespace = join_namespace(group_ns, self._text(entry["namespace"], sub, f"{here}.namespace"), here)
            return self.entries(entry["nodes"], sub, f"{here}.nodes", namespace)
        ((var, values),) = for_each.items()
        if isinstance(values, str):
            items = [v for v in re.split(r"[\s,]+", sub(values, f"{here}.for_each")) if v]
        else:
            items = [self._text(v, sub, f"{here}.for_each") for v in values]
        out: list[Entry] = []
        for item in items:
            inner = sub.child(**{var: item})
            namespace = group_ns
            if "namespace" in entry:
                namespace = join_namespace(group_ns, self._text(entry["namespace"], inner, f"{here}.namespace"), here)
            out += self.entries(entry["nodes"], inner, f"{here}[{var}={item}].nodes", namespace)
        return out

    def _common(self, entry: dict[str, Any], sub: Substituter, here: str) -> dict[str, Any]:
        env = {str(k): self._text(v, sub, f"{here}.env.{k}") for k, v in (entry.get("env") or {}).items()}
        respawn = self._bool(entry.get("respawn", False), sub, f"{here}.respawn")
        required = self._bool(entry.get("required", not respawn), sub, f"{here}.required")
        if respawn and required:
            raise LaunchError(
                f"{here}: 'respawn: true' and 'required: true' contradict (a required node stops the graph "
                "when it exits); drop one"
            )
        return {
            "env": env,
            "required": required,
            "respawn": respawn,
            "respawn_delay": self._float(entry.get("respawn_delay", 1.0), sub, f"{here}.respawn_delay"),
            "respawn_max_retries": int(self._float(entry.get("respawn_max_retries", -1), sub, f"{here}.respawn_max_retries")),
            "where": here,
        }

    def _process(self, entry: dict[str, Any], sub: Substituter, here: str) -> ProcessSpec:
        name = self._text(entry["name"], sub, f"{here}.name")
        if not _PROCESS_NAME.match(name):
            raise LaunchError(f"{here}: process name {name!r} may hold letters, digits, '_', '-', '.', '/'")
        raw = entry["command"]
        if isinstance(raw, str):
            import shlex

            words = shlex.split(sub(raw, f"{here}.command"))
        else:
            words = [self._text(w, sub, f"{here}.command[{j}]") for j, w in enumerate(raw)]
        if not words:
            raise LaunchError(f"{here}: 'command:' is empty after substitution")
        cwd = Path(self._text(entry["cwd"], sub, f"{here}.cwd")) if "cwd" in entry else None
        return ProcessSpec(name=name, command=tuple(words), cwd=cwd, **self._common(entry, sub, here))

    def _node(self, entry: dict[str, Any], sub: Substituter, here: str, group_ns: str) -> NodeSpec:
        executable = self._text(entry["executable"], sub, f"{here}.executable")
        if not _IDENT.match(executable):
            raise LaunchError(f"{here}: executable {executable!r} must be an identifier (the node's module name)")
        name = self._text(entry.get("name", executable), sub, f"{here}.name")
        if not _IDENT.match(name):
            raise LaunchError(
                f"{here}: node name {name!r} is not a valid ROS node name "
                "(letters, digits and '_', not starting with a digit; put the robot in 'namespace:')"
            )
        namespace = join_namespace(group_ns, self._text(entry.get("namespace", ""), sub, f"{here}.namespace"), here)
        package = self._text(entry.get("package", DEFAULT_PACKAGE), sub, f"{here}.package")
        module = self._text(entry.get("module", ""), sub, f"{here}.module")
        parameters: list[Path | dict[str, Any]] = []
        for j, item in enumerate(entry.get("parameters", [])):
            pwhere = f"{here}.parameters[{j}]"
            if isinstance(item, str):
                parameters.append(self._parameter_file(sub(item, pwhere), pwhere))
            else:
                parameters.append(flatten_parameters(self._values(item, sub, pwhere), pwhere))
        remappings = [
            (self._text(a, sub, f"{here}.remappings"), self._text(b, sub, f"{here}.remappings"))
            for a, b in _remap_pairs(entry.get("remappings", {}), here)
        ]
        for source, target in remappings:
            for topic in (source, target):
                if not topic or any(c.isspace() for c in topic) or ":=" in topic:
                    raise LaunchError(f"{here}: remapping {source!r} -> {target!r} is not a topic name")
        arguments = [self._text(a, sub, f"{here}.arguments") for a in entry.get("arguments", [])]
        container = self._text(entry.get("container", ""), sub, f"{here}.container").strip()
        if container and not container.startswith("/"):
            container = join_namespace(namespace, container, here)  # relative: in the node's namespace
        return NodeSpec(
            name=name,
            namespace=namespace,
            executable=executable,
            package=package,
            module=module,
            parameters=tuple(parameters),
            remappings=tuple(remappings),
            arguments=tuple(arguments),
            container=container,
            **self._common(entry, sub, here),
        )

    def _parameter_file(self, text: str, where: str) -> Path:
        path = Path(self.resolve_path(text, where))
        data = _load_yaml(path, f"{where}: parameter file")
        if not isinstance(data, dict) or not _has_ros_parameters(data):
            raise LaunchError(
                f"{where}: {path} is not a ROS 2 parameter file (expected 'NODE_NAME: ros__parameters: {{...}}' "
                "or '/**: ros__parameters: {...}'); pass other files as a path parameter instead, "
                "e.g. {hw_file: ${path:hw/jimmy.yaml}}"
            )
        return path

    # -- values

    def _text(self, value: Any, sub: Substituter, where: str) -> str:
        if not _is_scalar(value):
            raise LaunchError(f"{where}: expected a single value, got {value!r}")
        return sub(_scalar_text(value), where)

    def _bool(self, value: Any, sub: Substituter, where: str) -> bool:
        if isinstance(value, bool):
            return value
        text = self._text(value, sub, where).strip().lower()
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        raise LaunchError(f"{where}: {value!r} -> {text!r} is not a boolean (true/false/1/0)")

    def _float(self, value: Any, sub: Substituter, where: str) -> float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        text = self._text(value, sub, where)
        try:
            return float(text)
        except ValueError:
            raise LaunchError(f"{where}: {text!r} is not a number") from None

    def _values(self, value: Any, sub: Substituter, where: str) -> Any:
        """Substitute inside inline parameters; a substituted string is re-read as YAML, like launch_ros."""
        if isinstance(value, dict):
            return {str(k): self._values(v, sub, f"{where}.{k}") for k, v in value.items()}
        if isinstance(value, list):
            return [self._values(v, sub, where) for v in value]
        if isinstance(value, str) and not Substituter.has_substitution(value):
            return sub(value, where)
        if isinstance(value, str):
            text = sub(value, where)
            try:
                parsed = yaml.safe_load(text)
            except yaml.YAMLError:
                return text
            return parsed if isinstance(parsed, (str, int, float, bool, list)) and parsed is not None else text
        return value


def _remap_pairs(raw: Any, here: str) -> list[tuple[Any, Any]]:
    if isinstance(raw, dict):
        return list(raw.items())
    pairs = []
    for item in raw:
        if isinstance(item, str) and ":=" in item:
            a, _, b = item.partition(":=")
            pairs.append((a, b))
        elif isinstance(item, list) and len(item) == 2:
            pairs.append((item[0], item[1]))
        else:
            raise LaunchError(f"{here}: remapping {item!r} is not 'from:=to' or [from, to]")
    return pairs


def _has_ros_parameters(data: dict[str, Any], depth: int = 0) -> bool:
    if "ros__parameters" in data:
        return True
    return depth < 4 and any(isinstance(v, dict) and _has_ros_parameters(v, depth + 1) for v in data.values())


def join_namespace(outer: str, inner: str, where: str) -> str:
    """Join a group namespace and an entry namespace (absolute inner wins), normalised to ``/a/b``."""
    joined = inner if inner.startswith("/") else f"{outer.rstrip('/')}/{inner}"
    tokens = [t for t in joined.split("/") if t]
    for token in tokens:
        if not _IDENT.match(token):
            raise LaunchError(
                f"{where}: namespace {joined!r} has an invalid token {token!r} "
                "(letters, digits and '_', not starting with a digit)"
            )
    return "/" + "/".join(tokens)


def flatten_parameters(values: Any, where: str, prefix: str = "") -> dict[str, Any]:
    """Nested inline parameters -> ROS 2's dotted names (``{a: {b: 1}}`` -> ``{"a.b": 1}``)."""
    if not isinstance(values, dict):
        raise LaunchError(f"{where}: inline parameters must be a mapping name: value")
    flat: dict[str, Any] = {}
    for key, value in values.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten_parameters(value, where, f"{name}."))
        elif value is None:
            raise LaunchError(f"{where}: parameter {name!r} has no value")
        else:
            if isinstance(value, list) and len({type(v) for v in value}) > 1 and not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
            ):
                raise LaunchError(f"{where}: parameter {name!r} mixes types in a list ({value!r}); ROS 2 arrays hold one type")
            flat[name] = value
    return flat


def format_parameter_value(value: Any) -> str:
    """A value for ``-p name:=VALUE``: YAML, so that the node reads back the same type."""
    text = yaml.safe_dump(value, default_flow_style=True, width=1 << 30).strip()
    if text.endswith("\n..."):
        text = text[: -len("\n...")]
    return text.strip()


def check_unique(entries: Sequence[Entry]) -> None:
    """LaunchError when two entries have one full name or output label."""
    seen: dict[str, str] = {}
    for entry in entries:
        key = entry.full_name if isinstance(entry, NodeSpec) else entry.name
        if entry.label in seen or key in seen:
            raise LaunchError(
                f"{entry.where}: {key!r} is also {seen.get(entry.label) or seen.get(key)}; "
                "give each node a unique name or namespace"
            )
        seen[entry.label] = entry.where
        seen[key] = entry.where


def load_graph(
    path: str | os.PathLike[str],
    arguments: Mapping[str, str] | Sequence[str] = (),
    *,
    roots: Sequence[Path] | None = None,
    share: Path | None = None,
    strict: bool = True,
    environ: Mapping[str, str] | None = None,
) -> Graph:
    """Read a graph file and apply ``arguments`` (a mapping or ``["name:=value", ...]``).

    ``strict`` refuses arguments the graph does not declare (``ros2 launch`` passes its own, so
    the launch file turns it off).
    """
    given = parse_assignments(arguments) if not isinstance(arguments, Mapping) else dict(arguments)
    from playmates.launch.ros2_yaml import is_launch_file, load_launch

    if is_launch_file(path):
        path = Path(path)
        root_paths = tuple(Path(r) for r in roots) if roots is not None else default_roots(path, share)
        return load_launch(path, given, roots=root_paths, share=share, strict=strict, environ=environ)
    desc = read_graph(path)
    root_paths = tuple(Path(r) for r in roots) if roots is not None else default_roots(desc.path, share)
    resolver = _Resolver(desc, root_paths, environ)
    values = resolver.arguments(given, strict)
    sub = Substituter(values, resolver.resolve_path, environ)
    entries = resolver.entries(desc.entries, sub, f"{desc.path}: nodes", "/")
    check_unique(entries)
    if not entries:
        raise LaunchError(f"{desc.path}: no entry is left after the 'if:'/'unless:' conditions and arguments {values}")
    from playmates.launch.containers import compose

    return Graph(desc.path, desc.name, desc.description, values, compose(entries), root_paths)
